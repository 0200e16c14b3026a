#include <sdfcloth/sim/keyframes.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sdfcloth {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Hermite weights of p(a), p(b), and the tangents at a and b times the segment's duration, at
/// s in [0, 1].
struct Hermite {
    double pa, ma, pb, mb;
};
Hermite hermite(double s)
{
    const double s2 = s * s, s3 = s2 * s;
    return {2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2};
}

struct D3 {
    double x, y, z;
    D3 operator+(const D3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    D3 operator-(const D3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    D3 operator*(double s) const { return {x * s, y * s, z * s}; }
};
D3 toD(const Vec3f& v) { return {v.x, v.y, v.z}; }

/// Row-major rotation matrix of R = Rz * Ry * Rx (X applied first), angles in degrees.
void eulerMatrix(const D3& rot, double m[9])
{
    const double cx = std::cos(rot.x * kDeg), sx = std::sin(rot.x * kDeg);
    const double cy = std::cos(rot.y * kDeg), sy = std::sin(rot.y * kDeg);
    const double cz = std::cos(rot.z * kDeg), sz = std::sin(rot.z * kDeg);
    const double r[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                         sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                         -sy,     cy * sx,                cy * cx};
    std::copy(r, r + 9, m);
}

/// Degrees turned from rotation a to rotation b (row-major matrices), from the trace of B A^T.
double turnDegrees(const double a[9], const double b[9])
{
    double trace = 0.0;
    for (int i = 0; i < 9; ++i) trace += a[i] * b[i];
    return std::acos(std::max(-1.0, std::min(1.0, 0.5 * (trace - 1.0)))) / kDeg;
}

/// A slerp between two keys turns along the shorter arc; the Euler angles may say otherwise.
/// They do when an angle changes by half a turn or more, or when the path of the Euler angles
/// turns more than this many degrees farther than that arc ((0, 0, 0) to (179, 179, 179) is
/// 2 degrees apart as rotations; (0, 0, 0) to (90, 90, 90) turns 116 along the angles, 90 by
/// slerp, and passes).
constexpr double kSlerpDetourDegrees = 45.0;
constexpr int kEulerPathSamples = 16;

} // namespace

const char* toString(KeyInterpolation i) { return i == KeyInterpolation::Linear ? "linear" : "catmull-rom"; }
const char* toString(RotationInterpolation r) { return r == RotationInterpolation::Slerp ? "slerp" : "euler"; }

SettingCheck RigidTrackSettings::check() const
{
    if (!isFinite(pivot)) return SettingIssue{"pivot", "must be finite"};
    return std::nullopt;
}

Vec3f RigidTransform::rotate(const Vec3f& v) const
{
    return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
            r[6] * v.x + r[7] * v.y + r[8] * v.z};
}
Vec3f RigidTransform::rotateInverse(const Vec3f& v) const
{
    return {r[0] * v.x + r[3] * v.y + r[6] * v.z, r[1] * v.x + r[4] * v.y + r[7] * v.z,
            r[2] * v.x + r[5] * v.y + r[8] * v.z};
}
Vec3f RigidTransform::apply(const Vec3f& p) const { return rotate(p) + t; }
Vec3f RigidTransform::applyInverse(const Vec3f& p) const { return rotateInverse(p - t); }

RigidTrack::Quat RigidTrack::quatOf(const Vec3f& rotateDegrees)
{
    // q = qz * qy * qx, the quaternion of Rz * Ry * Rx.
    const double hx = 0.5 * rotateDegrees.x * kDeg, hy = 0.5 * rotateDegrees.y * kDeg, hz = 0.5 * rotateDegrees.z * kDeg;
    const double cx = std::cos(hx), sx = std::sin(hx), cy = std::cos(hy), sy = std::sin(hy);
    const double cz = std::cos(hz), sz = std::sin(hz);
    return {cz * cy * cx + sz * sy * sx, cz * cy * sx - sz * sy * cx, cz * sy * cx + sz * cy * sx,
            sz * cy * cx - cz * sy * sx};
}

RigidTrack::RigidTrack(std::vector<RigidKey> keys, const RigidTrackSettings& settings)
    : mKeys(std::move(keys)), mSettings(settings)
{
    if (const SettingCheck issue = settings.check()) throw ValueError("keyframes: " + issue->key + ": " + issue->problem);
    if (mKeys.empty()) throw ValueError("keyframes: need at least one key");
    for (std::size_t i = 0; i < mKeys.size(); ++i) check(i);
    if (mSettings.rotation == RotationInterpolation::Slerp) {
        mQuats.reserve(mKeys.size());
        for (const RigidKey& k : mKeys) mQuats.push_back(alignedQuat(k.rotateDegrees));
    }
}

RigidTrack::Quat RigidTrack::alignedQuat(const Vec3f& rotateDegrees) const
{
    Quat q = quatOf(rotateDegrees);
    if (!mQuats.empty()) {
        const Quat& p = mQuats.back();
        if (p.w * q.w + p.x * q.x + p.y * q.y + p.z * q.z < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
    }
    return q;
}

void RigidTrack::check(std::size_t i) const
{
    const RigidKey& k = mKeys[i];
    if (!std::isfinite(k.time) || !isFinite(k.translate) || !isFinite(k.rotateDegrees))
        throw ValueError("keyframes: key " + std::to_string(i) + " is not finite");
    if (i == 0) return;
    const RigidKey& prev = mKeys[i - 1];
    if (!(k.time > prev.time))
        throw ValueError("keyframes: key times must be strictly increasing (key " + std::to_string(i) + ")");
    if (mSettings.rotation != RotationInterpolation::Slerp) return;
    const std::string pair = "keyframes: keys " + std::to_string(i - 1) + " and " + std::to_string(i);
    const char* advice = "slerp takes the shorter way round: add keys in between, or interpolate rotations per "
                         "Euler angle (rotation: euler)";
    const Vec3f d = k.rotateDegrees - prev.rotateDegrees;
    const float axisTurn = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
    if (!(axisTurn < 180.f))
        throw ValueError(pair + " turn by " + std::to_string(int(std::lround(axisTurn))) + " degrees about one axis; " +
                         advice);
    double a[9], b[9], along = 0.0;
    eulerMatrix(toD(prev.rotateDegrees), a);
    eulerMatrix(toD(k.rotateDegrees), b);
    const double arc = turnDegrees(a, b);
    for (int j = 1; j <= kEulerPathSamples; ++j) {
        eulerMatrix(toD(prev.rotateDegrees) + toD(d) * (double(j) / kEulerPathSamples), b);
        along += turnDegrees(a, b);
        std::copy(b, b + 9, a);
    }
    if (along - arc > kSlerpDetourDegrees)
        throw ValueError(pair + " turn by " + std::to_string(int(std::lround(along))) +
                         " degrees along their Euler angles but by " + std::to_string(int(std::lround(arc))) +
                         " as rotations; " + advice);
}

void RigidTrack::append(const RigidKey& key)
{
    const bool slerp = mSettings.rotation == RotationInterpolation::Slerp;
    mKeys.reserve(mKeys.size() + 1);
    if (slerp) mQuats.reserve(mQuats.size() + 1);
    mKeys.push_back(key);
    try {
        check(mKeys.size() - 1);
    } catch (...) {
        mKeys.pop_back();
        throw;
    }
    if (slerp) mQuats.push_back(alignedQuat(key.rotateDegrees));
}

RigidTransform RigidTrack::at(double t) const
{
    // The segment [a, b] around t and where t lies in it (s in [0, 1]); a == b outside the keys.
    std::size_t a = 0, b = 0;
    double s = 0.0;
    if (t >= mKeys.back().time) {
        a = b = mKeys.size() - 1;
    } else if (t > mKeys.front().time) {
        b = std::size_t(std::upper_bound(mKeys.begin(), mKeys.end(), t,
                                         [](double v, const RigidKey& k) { return v < k.time; }) -
                        mKeys.begin());
        a = b - 1;
        s = (t - mKeys[a].time) / (mKeys[b].time - mKeys[a].time);
    }
    const bool spline = mSettings.interpolation == KeyInterpolation::CatmullRom && a != b;
    const double dt = a != b ? mKeys[b].time - mKeys[a].time : 0.0;
    const Hermite h = hermite(s);
    // Channel get(key index) interpolated at t (linearly, or by the spline through the keys).
    const auto interpolate = [&](auto get) {
        using V = decltype(get(std::size_t(0)));
        const V va = get(a), vb = get(b);
        if (!spline) return va + (vb - va) * s;
        // The tangent at key i: its neighbours' chord over their time span, one-sided at the ends.
        const auto tangent = [&](std::size_t i) {
            const std::size_t lo = i > 0 ? i - 1 : i, hi = i + 1 < mKeys.size() ? i + 1 : i;
            return (get(hi) - get(lo)) * (1.0 / (mKeys[hi].time - mKeys[lo].time));
        };
        return va * h.pa + tangent(a) * (h.ma * dt) + vb * h.pb + tangent(b) * (h.mb * dt);
    };
    const D3 tr = interpolate([&](std::size_t i) { return toD(mKeys[i].translate); });
    double m[9];
    if (mSettings.rotation == RotationInterpolation::Euler) {
        eulerMatrix(interpolate([&](std::size_t i) { return toD(mKeys[i].rotateDegrees); }), m);
    } else {
        Quat q;
        const Quat& qa = mQuats[a];
        const Quat& qb = mQuats[b];
        if (spline) {
            // The spline of the components (hemisphere aligned along the track), normalised.
            struct Q4 {
                double w, x, y, z;
                Q4 operator+(const Q4& o) const { return {w + o.w, x + o.x, y + o.y, z + o.z}; }
                Q4 operator-(const Q4& o) const { return {w - o.w, x - o.x, y - o.y, z - o.z}; }
                Q4 operator*(double k) const { return {w * k, x * k, y * k, z * k}; }
            };
            const Q4 r = interpolate([&](std::size_t i) { return Q4{mQuats[i].w, mQuats[i].x, mQuats[i].y, mQuats[i].z}; });
            q = {r.w, r.x, r.y, r.z};
        } else if (a == b || s == 0.0) {
            q = qa;
        } else {
            const double c = std::min(1.0, qa.w * qb.w + qa.x * qb.x + qa.y * qb.y + qa.z * qb.z);
            const double angle = std::acos(c);
            double ka = 1.0 - s, kb = s;
            if (angle > 1e-9) {
                const double sa = std::sin(angle);
                ka = std::sin((1.0 - s) * angle) / sa;
                kb = std::sin(s * angle) / sa;
            }
            q = {ka * qa.w + kb * qb.w, ka * qa.x + kb * qb.x, ka * qa.y + kb * qb.y, ka * qa.z + kb * qb.z};
        }
        const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
        const double w = q.w / n, x = q.x / n, y = q.y / n, z = q.z / n;
        const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                             2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                             2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
        std::copy(r, r + 9, m);
    }
    // p -> R (p - pivot) + pivot + translate.
    const D3 pv = toD(mSettings.pivot);
    const D3 rp{m[0] * pv.x + m[1] * pv.y + m[2] * pv.z, m[3] * pv.x + m[4] * pv.y + m[5] * pv.z,
                m[6] * pv.x + m[7] * pv.y + m[8] * pv.z};
    const D3 t3 = tr + pv - rp;
    RigidTransform x;
    for (int i = 0; i < 9; ++i) x.r[i] = float(m[i]);
    x.t = {float(t3.x), float(t3.y), float(t3.z)};
    return x;
}

} // namespace sdfcloth
