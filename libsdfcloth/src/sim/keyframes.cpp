#include <sdfcloth/sim/keyframes.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>

namespace sdfcloth {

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

RigidTrack::RigidTrack(std::vector<RigidKey> keys) : mKeys(std::move(keys))
{
    if (mKeys.empty()) throw ValueError("keyframes: need at least one key");
    for (std::size_t i = 0; i < mKeys.size(); ++i) {
        const RigidKey& k = mKeys[i];
        if (!std::isfinite(k.time) || !isFinite(k.translate) || !isFinite(k.rotateDegrees)) {
            throw ValueError("keyframes: key " + std::to_string(i) + " is not finite");
        }
        if (i > 0 && !(k.time > mKeys[i - 1].time)) {
            throw ValueError("keyframes: key times must be strictly increasing (key " + std::to_string(i) + ")");
        }
    }
}

RigidTransform RigidTrack::at(double t) const
{
    Vec3f tr, rot;
    if (t <= mKeys.front().time) {
        tr = mKeys.front().translate, rot = mKeys.front().rotateDegrees;
    } else if (t >= mKeys.back().time) {
        tr = mKeys.back().translate, rot = mKeys.back().rotateDegrees;
    } else {
        const auto it = std::upper_bound(mKeys.begin(), mKeys.end(), t,
                                         [](double v, const RigidKey& k) { return v < k.time; });
        const RigidKey& b = *it;
        const RigidKey& a = *(it - 1);
        const float f = float((t - a.time) / (b.time - a.time));
        tr = a.translate + (b.translate - a.translate) * f;
        rot = a.rotateDegrees + (b.rotateDegrees - a.rotateDegrees) * f;
    }
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    const double cx = std::cos(rot.x * kDeg), sx = std::sin(rot.x * kDeg);
    const double cy = std::cos(rot.y * kDeg), sy = std::sin(rot.y * kDeg);
    const double cz = std::cos(rot.z * kDeg), sz = std::sin(rot.z * kDeg);
    // R = Rz * Ry * Rx (X applied first).
    const double m[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                         sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                         -sy,     cy * sx,                cy * cx};
    RigidTransform x;
    for (int i = 0; i < 9; ++i) x.r[i] = float(m[i]);
    x.t = tr;
    return x;
}

} // namespace sdfcloth
