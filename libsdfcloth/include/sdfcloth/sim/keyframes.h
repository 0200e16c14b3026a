// Keyframed motion for kinematic pins and moving colliders: piecewise-linear in time,
// held constant before the first and after the last key.
#pragma once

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

/// Throws ValueError when keys are empty or times are not strictly increasing / not finite.
class RigidTrack {
public:
    explicit RigidTrack(std::vector<RigidKey> keys);
    /// Linear interpolation of translation and Euler angles between the two keys around t.
    RigidTransform at(double t) const;
    const std::vector<RigidKey>& keys() const { return mKeys; }

private:
    std::vector<RigidKey> mKeys;
};

} // namespace sdfcloth
