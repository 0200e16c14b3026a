// Random points for field tests: std::mt19937 (specified bit for bit) through libstdc++'s
// uniform_real_distribution, so the points are the same for every run of one toolchain.
#pragma once

#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <random>
#include <vector>

namespace sdfcloth::test {

/// (n, 3) points uniform in the cube [-extent, extent]^3, from `seed`.
inline std::vector<Vec3f> randomPoints(std::size_t n, float extent, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-extent, extent);
    std::vector<Vec3f> p(n);
    for (auto& x : p) x = {u(rng), u(rng), u(rng)}; // braced: evaluated left to right
    return p;
}

} // namespace sdfcloth::test
