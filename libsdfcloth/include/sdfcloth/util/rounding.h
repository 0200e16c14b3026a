// Float floor and round-to-nearest, inline, with the bits of std::floor and std::nearbyint
// (default rounding mode) for every input. Built for x86-64's baseline, which has no SSE4.1
// round instruction, std::floor and std::nearbyint are library calls; the sampling kernels
// round three coordinates per query.
#pragma once

#include <cmath>

namespace sdfcloth {

/// floor(x): the largest integer <= x; -0 stays -0, NaN and |x| >= 2^23 (already integers,
/// infinities) pass through.
inline float floorExact(float x)
{
    if (!(std::fabs(x) < 8388608.f)) return x;
    const float t = float(int(x)); // towards zero
    return std::copysign(t > x ? t - 1.f : t, x);
}

/// nearbyint(x) in round-to-nearest-even: |x| + 2^23 lies where floats are the integers, so
/// the addition rounds it (ties to even) and the subtraction is exact. The sign is x's (-0.4
/// gives -0); NaN and |x| >= 2^23 pass through. Needs the default rounding mode and no
/// reassociation of float arithmetic (no -ffast-math), as the library is built.
inline float nearbyintExact(float x)
{
    const float a = std::fabs(x);
    if (!(a < 8388608.f)) return x;
    return std::copysign((a + 8388608.f) - 8388608.f, x);
}

} // namespace sdfcloth
