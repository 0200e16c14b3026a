// Exact analytic SDFs: references for tests and accuracy reports, and cheap colliders.
//
// All are exact Euclidean distances (|grad phi| = 1 wherever the gradient exists). Where it
// does not (a sphere's centre, a box's medial planes, a torus' core circle) the gradient is a
// one-sided choice documented per shape, never NaN.
#pragma once

#include <sdfcloth/sdf/sdf.h>

namespace sdfcloth {

/// Half-space below a plane: phi(p) = dot(n, p) - offset, n normalised on construction.
/// The solid is where dot(n, p) < offset; the gradient is n everywhere.
class PlaneSdf final : public Sdf {
public:
    PlaneSdf(const Vec3f& normal, float offset);
    float wsValue(const Vec3f& p) const override;
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mNormal;
    float mOffset;
};

/// Solid ball. At the exact centre the gradient is +Y.
class SphereSdf final : public Sdf {
public:
    SphereSdf(const Vec3f& center, float radius);
    float wsValue(const Vec3f& p) const override;
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mCenter;
    float mRadius;
};

/// Axis-aligned box with half-extents `halfExtents`, its edges and corners rounded by
/// `rounding` (0: sharp; the rounded box's outer size stays halfExtents). Inside, the gradient
/// is the normal of the nearest face (ties broken towards x, then y, then z).
class BoxSdf final : public Sdf {
public:
    BoxSdf(const Vec3f& center, const Vec3f& halfExtents, float rounding = 0.f);
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mCenter, mHalf;
    float mRounding;
};

/// Capsule: all points within `radius` of segment a-b. On the segment itself the gradient is
/// a fixed direction perpendicular to it.
class CapsuleSdf final : public Sdf {
public:
    CapsuleSdf(const Vec3f& a, const Vec3f& b, float radius);
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mA, mB;
    float mRadius;
};

/// Torus around the Y axis through `center`: core circle of radius `majorRadius` in the XZ
/// plane, tube radius `minorRadius`. On the core circle the gradient is +Y; on the Y axis,
/// where the radial direction is undefined, +X stands in for it.
class TorusSdf final : public Sdf {
public:
    TorusSdf(const Vec3f& center, float majorRadius, float minorRadius);
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mCenter;
    float mMajor, mMinor;
};

/// Solid right circular cone: a disk of radius `baseRadius` at `baseCenter`, narrowing to a
/// point at `apex`. The distance is exact everywhere (to the base disk or the slanted side,
/// whichever is nearer), so the tip is as sharp as the shape: a test for contacts at points.
/// On the axis, where the radial direction is undefined, a fixed perpendicular stands in.
class ConeSdf final : public Sdf {
public:
    ConeSdf(const Vec3f& baseCenter, const Vec3f& apex, float baseRadius);
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override;
    BBox3f wsBounds() const override;
    std::string describe() const override;

private:
    Vec3f mBase, mApex, mAxis; // mAxis: unit, base -> apex
    float mHeight, mRadius;
};

} // namespace sdfcloth
