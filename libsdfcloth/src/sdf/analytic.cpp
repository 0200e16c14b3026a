#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sdfcloth {
namespace {

constexpr float kInf = INFINITY;

BBox3f infiniteBox() { return BBox3f{Vec3f{-kInf, -kInf, -kInf}, Vec3f{kInf, kInf, kInf}}; }

void requireFinite(const Vec3f& v, const char* what)
{
    if (!isFinite(v)) throw ValueError(std::string(what) + ": must be finite");
}
void requirePositive(float v, const char* what)
{
    if (!(v > 0.f) || !std::isfinite(v)) throw ValueError(std::string(what) + ": must be > 0 and finite");
}

std::string fmt(const Vec3f& v)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v.x, v.y, v.z);
    return buf;
}

} // namespace

float Sdf::wsValue(const Vec3f& p) const
{
    Vec3f g;
    return wsValueAndGradient(p, &g);
}

// The default batched path for shapes that have nothing faster: a TBB loop over single queries.
// (Defined here rather than in sdf.h so that header does not pull in TBB.)
void Sdf::wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              if (grad) {
                                  const float v = wsValueAndGradient(points[i], &grad[i]);
                                  if (phi) phi[i] = v;
                              } else if (phi) {
                                  phi[i] = wsValue(points[i]);
                              }
                          }
                      });
}

// ---- plane ------------------------------------------------------------------------------
PlaneSdf::PlaneSdf(const Vec3f& normal, float offset) : mNormal(normalizedOrZero(normal)), mOffset(offset)
{
    if (lengthSq(mNormal) == 0.f) throw ValueError("plane normal: must be a non-zero finite vector");
    if (!std::isfinite(offset)) throw ValueError("plane offset: must be finite");
}
float PlaneSdf::wsValue(const Vec3f& p) const { return dot(mNormal, p) - mOffset; }
float PlaneSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    *grad = mNormal;
    return wsValue(p);
}
BBox3f PlaneSdf::wsBounds() const { return infiniteBox(); }
std::string PlaneSdf::describe() const
{
    char buf[64];
    std::snprintf(buf, sizeof buf, ", offset %g", mOffset);
    return "plane normal " + fmt(mNormal) + buf;
}

// ---- sphere -----------------------------------------------------------------------------
SphereSdf::SphereSdf(const Vec3f& center, float radius) : mCenter(center), mRadius(radius)
{
    requireFinite(center, "sphere center");
    requirePositive(radius, "sphere radius");
}
float SphereSdf::wsValue(const Vec3f& p) const { return length(p - mCenter) - mRadius; }
float SphereSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    const Vec3f d = p - mCenter;
    const float l = length(d);
    *grad = l > 0.f ? d / l : Vec3f{0.f, 1.f, 0.f};
    return l - mRadius;
}
BBox3f SphereSdf::wsBounds() const
{
    const Vec3f r{mRadius, mRadius, mRadius};
    return {mCenter - r, mCenter + r};
}
std::string SphereSdf::describe() const
{
    char buf[64];
    std::snprintf(buf, sizeof buf, ", radius %g", mRadius);
    return "sphere center " + fmt(mCenter) + buf;
}

// ---- box --------------------------------------------------------------------------------
BoxSdf::BoxSdf(const Vec3f& center, const Vec3f& halfExtents, float rounding)
    : mCenter(center), mHalf(halfExtents), mRounding(rounding)
{
    requireFinite(center, "box center");
    requirePositive(halfExtents.x, "box half-extent x");
    requirePositive(halfExtents.y, "box half-extent y");
    requirePositive(halfExtents.z, "box half-extent z");
    if (!(rounding >= 0.f) || rounding > std::min({halfExtents.x, halfExtents.y, halfExtents.z}))
        throw ValueError("box rounding: must be in [0, smallest half-extent]");
}
float BoxSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    const Vec3f d = p - mCenter;
    const Vec3f inner = mHalf - Vec3f{mRounding, mRounding, mRounding};
    const Vec3f q{std::fabs(d.x) - inner.x, std::fabs(d.y) - inner.y, std::fabs(d.z) - inner.z};
    const Vec3f qp{std::max(q.x, 0.f), std::max(q.y, 0.f), std::max(q.z, 0.f)};
    const float outside = length(qp);
    const auto sgn = [](float v) { return v < 0.f ? -1.f : 1.f; };
    if (outside > 0.f) {
        *grad = Vec3f{qp.x * sgn(d.x), qp.y * sgn(d.y), qp.z * sgn(d.z)} / outside;
        return outside - mRounding;
    }
    // Inside the inner box: the nearest face wins.
    int axis = 0;
    if (q.y > q[axis]) axis = 1;
    if (q.z > q[axis]) axis = 2;
    Vec3f g{};
    g[axis] = sgn(d[axis]);
    *grad = g;
    return q[axis] - mRounding;
}
BBox3f BoxSdf::wsBounds() const { return {mCenter - mHalf, mCenter + mHalf}; }
std::string BoxSdf::describe() const
{
    char buf[64];
    std::snprintf(buf, sizeof buf, ", rounding %g", mRounding);
    return "box center " + fmt(mCenter) + ", half-extents " + fmt(mHalf) + buf;
}

// ---- capsule ----------------------------------------------------------------------------
CapsuleSdf::CapsuleSdf(const Vec3f& a, const Vec3f& b, float radius) : mA(a), mB(b), mRadius(radius)
{
    requireFinite(a, "capsule a");
    requireFinite(b, "capsule b");
    requirePositive(radius, "capsule radius");
}
float CapsuleSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    const Vec3f pa = p - mA, ba = mB - mA;
    const float bb = dot(ba, ba);
    const float h = bb > 0.f ? std::clamp(dot(pa, ba) / bb, 0.f, 1.f) : 0.f;
    const Vec3f d = pa - ba * h;
    const float l = length(d);
    if (l > 0.f) {
        *grad = d / l;
    } else {
        // On the axis: any direction perpendicular to it; take the one off the least-aligned axis.
        const Vec3f ax = std::fabs(ba.x) <= std::fabs(ba.y) && std::fabs(ba.x) <= std::fabs(ba.z)
                             ? Vec3f{1, 0, 0}
                             : (std::fabs(ba.y) <= std::fabs(ba.z) ? Vec3f{0, 1, 0} : Vec3f{0, 0, 1});
        const Vec3f perp = normalizedOrZero(cross(ba, ax));
        *grad = lengthSq(perp) > 0.f ? perp : Vec3f{0.f, 1.f, 0.f};
    }
    return l - mRadius;
}
BBox3f CapsuleSdf::wsBounds() const
{
    BBox3f b;
    const Vec3f r{mRadius, mRadius, mRadius};
    b.expand(mA - r);
    b.expand(mA + r);
    b.expand(mB - r);
    b.expand(mB + r);
    return b;
}
std::string CapsuleSdf::describe() const
{
    char buf[64];
    std::snprintf(buf, sizeof buf, ", radius %g", mRadius);
    return "capsule " + fmt(mA) + " - " + fmt(mB) + buf;
}

// ---- torus ------------------------------------------------------------------------------
TorusSdf::TorusSdf(const Vec3f& center, float majorRadius, float minorRadius)
    : mCenter(center), mMajor(majorRadius), mMinor(minorRadius)
{
    requireFinite(center, "torus center");
    requirePositive(majorRadius, "torus major radius");
    requirePositive(minorRadius, "torus minor radius");
}
float TorusSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    const Vec3f d = p - mCenter;
    const float rxz = std::sqrt(d.x * d.x + d.z * d.z);
    const Vec3f radial = rxz > 0.f ? Vec3f{d.x / rxz, 0.f, d.z / rxz} : Vec3f{1.f, 0.f, 0.f};
    const float qx = rxz - mMajor, qy = d.y;
    const float l = std::sqrt(qx * qx + qy * qy);
    *grad = l > 0.f ? (radial * qx + Vec3f{0.f, qy, 0.f}) / l : Vec3f{0.f, 1.f, 0.f};
    return l - mMinor;
}
BBox3f TorusSdf::wsBounds() const
{
    const float e = mMajor + mMinor;
    return {mCenter - Vec3f{e, mMinor, e}, mCenter + Vec3f{e, mMinor, e}};
}
std::string TorusSdf::describe() const
{
    char buf[96];
    std::snprintf(buf, sizeof buf, ", radii %g / %g", mMajor, mMinor);
    return "torus center " + fmt(mCenter) + buf;
}

// ---- cone -------------------------------------------------------------------------------
ConeSdf::ConeSdf(const Vec3f& baseCenter, const Vec3f& apex, float baseRadius)
    : mBase(baseCenter), mApex(apex), mRadius(baseRadius)
{
    requireFinite(baseCenter, "cone base center");
    requireFinite(apex, "cone apex");
    requirePositive(baseRadius, "cone base radius");
    mHeight = length(apex - baseCenter);
    requirePositive(mHeight, "cone height (apex - base center)");
    mAxis = (apex - baseCenter) / mHeight;
}
float ConeSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    // In the half-plane through the axis: r >= 0 from the axis, y along it from the base.
    // The cross-section is the triangle (0,0), (R,0), (0,H); its boundary (the axis side
    // excluded, it is interior to the solid of revolution) is the base segment and the slant.
    const Vec3f d = p - mBase;
    const float y = dot(d, mAxis);
    const Vec3f radialVec = d - mAxis * y;
    const float r = length(radialVec);
    Vec3f radial;
    if (r > 0.f) {
        radial = radialVec / r;
    } else {
        const Vec3f ax = std::fabs(mAxis.x) <= std::fabs(mAxis.y) && std::fabs(mAxis.x) <= std::fabs(mAxis.z)
                             ? Vec3f{1, 0, 0}
                             : (std::fabs(mAxis.y) <= std::fabs(mAxis.z) ? Vec3f{0, 1, 0} : Vec3f{0, 0, 1});
        radial = normalizedOrZero(cross(mAxis, ax));
    }
    const float R = mRadius, H = mHeight;
    // Nearest point on the base segment (0..R, 0).
    const float br = std::clamp(r, 0.f, R);
    float cr = br, cy = 0.f;
    float dist2 = (r - br) * (r - br) + y * y;
    // Nearest point on the slant (R, 0) -> (0, H).
    const float er = -R, ey = H;
    const float t = std::clamp(((r - R) * er + y * ey) / (er * er + ey * ey), 0.f, 1.f);
    const float sr = R + er * t, sy = ey * t;
    const float slant2 = (r - sr) * (r - sr) + (y - sy) * (y - sy);
    if (slant2 < dist2) {
        dist2 = slant2;
        cr = sr;
        cy = sy;
    }
    const bool inside = y > 0.f && y < H && r < R * (1.f - y / H);
    const float dist = std::sqrt(dist2);
    float gr = r - cr, gy = y - cy;
    if (dist > 0.f) {
        gr /= dist;
        gy /= dist;
        if (inside) { // phi = -dist: the gradient points from p towards the nearest point
            gr = -gr;
            gy = -gy;
        }
    } else { // on the surface: the outward normal of the nearer feature
        const float sl = std::sqrt(R * R + H * H);
        if (cy == 0.f && cr < R) gr = 0.f, gy = -1.f;
        else gr = H / sl, gy = R / sl;
    }
    *grad = radial * gr + mAxis * gy;
    return inside ? -dist : dist;
}
BBox3f ConeSdf::wsBounds() const
{
    BBox3f b;
    // The base disk's box (per axis: R * sqrt(1 - a_i^2)) and the apex.
    const Vec3f e{mRadius * std::sqrt(std::max(0.f, 1.f - mAxis.x * mAxis.x)),
                  mRadius * std::sqrt(std::max(0.f, 1.f - mAxis.y * mAxis.y)),
                  mRadius * std::sqrt(std::max(0.f, 1.f - mAxis.z * mAxis.z))};
    b.expand(mBase - e);
    b.expand(mBase + e);
    b.expand(mApex);
    return b;
}
std::string ConeSdf::describe() const
{
    char buf[64];
    std::snprintf(buf, sizeof buf, ", base radius %g", mRadius);
    return "cone base " + fmt(mBase) + " apex " + fmt(mApex) + buf;
}

} // namespace sdfcloth
