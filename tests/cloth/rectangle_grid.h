// A rectangle cloth model for tests: rows x cols vertices over w x h m, horizontal (the
// generator's default placement), density 0.2 kg/m^2. Shared by the chain tests
// (tests/cloth/test_chains.cpp) and the stretch and bending tests (tests/sim/test_stretch_bending.cpp).
#pragma once

#include <sdfcloth/cloth/model.h>

namespace sdfcloth::test {

inline ClothModel rectangleGrid(int rows, int cols, float w = 1.f, float h = 1.f)
{
    RectangleSettings r;
    r.rows = rows;
    r.columns = cols;
    r.width = w;
    r.height = h;
    return makeRectangleModel(r, 0.2f);
}

} // namespace sdfcloth::test
