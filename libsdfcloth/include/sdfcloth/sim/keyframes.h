// Keyframed rigid motion for kinematic pins and moving colliders: translation and rotation keys
// over time, interpolated linearly or by a Catmull-Rom spline, rotations as quaternions (slerp)
// or per Euler angle, held constant before the first and after the last key.
#pragma once

#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/vec.h>

#include <vector>

namespace sdfcloth {

struct RigidKey {
    double time = 0.0;             ///< s, strictly increasing along a track
    Vec3f translate{};             ///< m
    Vec3f rotateDegrees{};         ///< Euler angles about X, then Y, then Z, degrees
};

/// A rigid transform p -> R p + t.
struct RigidTransform {
    float r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; ///< row-major rotation
    Vec3f t{};

    Vec3f apply(const Vec3f& p) const;
    /// R^T (p - t): world to local.
    Vec3f applyInverse(const Vec3f& p) const;
    Vec3f rotate(const Vec3f& v) const;
    Vec3f rotateInverse(const Vec3f& v) const;
};

/// How a track moves between its keys.
enum class KeyInterpolation {
    /// Straight from key to key at constant speed ("linear"): speed jumps at every key.
    Linear,
    /// A cubic Hermite spline through the keys whose tangent at each key is the chord of its two
    /// neighbours over their time span (Catmull-Rom on non-uniform times; one-sided at the ends;
    /// "catmull-rom"): velocity continuous across keys. It may overshoot between keys where
    /// the motion turns sharply.
    CatmullRom,
};
/// "linear", "catmull-rom".
const char* toString(KeyInterpolation i);

/// How rotations are interpolated.
enum class RotationInterpolation {
    /// The keys' rotations as unit quaternions, along the shorter great arc between two keys
    /// ("slerp"; with Catmull-Rom, the spline of the quaternions' components, hemisphere
    /// aligned to the previous key, normalised): the rotation turns about one axis at a steady
    /// rate between two keys, whatever their Euler angles. Consecutive keys are refused where
    /// the shorter arc is not the turn their Euler angles describe: an angle changes by 180
    /// degrees or more, or the path of the angles turns more than 45 degrees farther than the
    /// arc ((0, 0, 0) to (179, 179, 179) is 2 degrees apart as rotations). Add keys in between,
    /// or interpolate per Euler angle.
    Slerp,
    /// Each Euler angle on its own ("euler"): a key pair may turn by any angle (0 to 720 is two
    /// turns), but the axis of a combined rotation wanders between keys.
    Euler,
};
/// "slerp", "euler".
const char* toString(RotationInterpolation r);

/// A track's settings: where it turns about and how it interpolates (the scene's "motion" keys
/// "pivot", "interpolation", "rotation").
struct RigidTrackSettings {
    /// The point of the moving body's own frame that its rotation turns about, m: a key maps
    /// p to R (p - pivot) + pivot + translate.
    Vec3f pivot{};
    KeyInterpolation interpolation = KeyInterpolation::Linear;
    RotationInterpolation rotation = RotationInterpolation::Slerp;

    /// "pivot" when it is not finite; none otherwise.
    SettingCheck check() const;
};

/// Throws ValueError when keys are empty, not finite, times not strictly increasing, or (slerp)
/// two consecutive keys whose shorter arc is not the turn their Euler angles describe.
class RigidTrack {
public:
    explicit RigidTrack(std::vector<RigidKey> keys, const RigidTrackSettings& settings = {});
    /// The transform at time t, s: the keys' translation and rotation interpolated as the
    /// settings say, about the pivot.
    RigidTransform at(double t) const;
    const std::vector<RigidKey>& keys() const { return mKeys; }
    const RigidTrackSettings& settings() const { return mSettings; }
    /// Adds a key after the last (a host driving the track as it goes). Throws ValueError, and
    /// keeps the track as it was, for a key the constructor would refuse after the others.
    void append(const RigidKey& key);

private:
    struct Quat {
        double w = 1, x = 0, y = 0, z = 0;
    };
    static Quat quatOf(const Vec3f& rotateDegrees);
    /// quatOf, in the hemisphere of the last key's (so slerp takes the shorter arc).
    Quat alignedQuat(const Vec3f& rotateDegrees) const;
    void check(std::size_t i) const;

    std::vector<RigidKey> mKeys;
    RigidTrackSettings mSettings;
    std::vector<Quat> mQuats; // slerp: each key's rotation, hemisphere aligned to the key before
};

} // namespace sdfcloth
