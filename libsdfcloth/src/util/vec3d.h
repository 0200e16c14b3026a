// Private: a double-precision 3-vector for reference geometry (winding numbers, exact
// distances), where float round-off would show in the results.
#pragma once

#include <sdfcloth/util/vec.h>

#include <cmath>

namespace sdfcloth {
namespace {

struct D3 {
    double x = 0., y = 0., z = 0.;
};
inline D3 toD3(const Vec3f& v) { return {double(v.x), double(v.y), double(v.z)}; }
inline Vec3f toVec3f(const D3& v) { return {float(v.x), float(v.y), float(v.z)}; }
inline D3 operator+(const D3& a, const D3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline D3 operator-(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline D3 operator*(const D3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline D3 cross(const D3& a, const D3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const D3& a) { return std::sqrt(dot(a, a)); }
/// Component i (0: x, 1: y, 2: z).
inline double comp(const D3& a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }

} // namespace
} // namespace sdfcloth
