// Small value types shared by every module: a 3-vector of floats and a triangle of indices.
//
// They are plain standard-layout structs so that a std::vector<Vec3f> is an (N,3) float32
// array in memory (numpy, OpenVDB's Vec3s and NanoVDB's Vec3f all share that layout), and so
// that public headers do not drag Eigen or OpenVDB into every translation unit.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace sdfcloth {

struct Vec3f {
    float x = 0.f, y = 0.f, z = 0.f;

    constexpr Vec3f() = default;
    constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}

    constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }

    constexpr Vec3f operator+(const Vec3f& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3f operator-(const Vec3f& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3f operator-() const { return {-x, -y, -z}; }
    constexpr Vec3f operator*(float s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3f operator/(float s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3f& operator+=(const Vec3f& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3f& operator-=(const Vec3f& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3f& operator*=(float s) { x *= s; y *= s; z *= s; return *this; }
    constexpr bool operator==(const Vec3f& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3f& o) const { return !(*this == o); }
};

constexpr Vec3f operator*(float s, const Vec3f& v) { return v * s; }
constexpr float dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3f cross(const Vec3f& a, const Vec3f& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(const Vec3f& v) { return std::sqrt(dot(v, v)); }
constexpr float lengthSq(const Vec3f& v) { return dot(v, v); }
inline bool isFinite(const Vec3f& v)
{
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
/// Unit vector along v, or the zero vector when |v| is zero or not finite (never NaN).
inline Vec3f normalizedOrZero(const Vec3f& v)
{
    const float l = length(v);
    return (l > 0.f && std::isfinite(l)) ? v / l : Vec3f{};
}

/// Indices of a triangle's three corners into a position array, counter-clockwise seen from
/// outside (the side its normal (p1-p0)x(p2-p0) points to).
using Tri = std::array<std::uint32_t, 3>;

/// Axis-aligned box in world units. Empty when min > max on any axis.
struct BBox3f {
    Vec3f min{INFINITY, INFINITY, INFINITY};
    Vec3f max{-INFINITY, -INFINITY, -INFINITY};

    bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    /// Grows the box to hold p. A NaN coordinate is ignored (as std::fmin/fmax would: min and
    /// max are never NaN), written as compares so that it compiles to minss/maxss, not libm
    /// calls (it runs per element per substep in contact detection).
    void expand(const Vec3f& p)
    {
        min = {p.x < min.x ? p.x : min.x, p.y < min.y ? p.y : min.y, p.z < min.z ? p.z : min.z};
        max = {p.x > max.x ? p.x : max.x, p.y > max.y ? p.y : max.y, p.z > max.z ? p.z : max.z};
    }
    Vec3f extent() const { return empty() ? Vec3f{} : max - min; }
    Vec3f center() const { return (min + max) * 0.5f; }
};

} // namespace sdfcloth
