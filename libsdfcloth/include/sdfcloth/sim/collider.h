// A collider: any Sdf (baked grid or analytic shape), optionally moving along a keyframed rigid
// path, with vertex contacts (contacts inside edges and faces arrive with issue 4).
#pragma once

#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/sim/effect.h>
#include <sdfcloth/sim/keyframes.h>

#include <memory>
#include <optional>
#include <string>

namespace sdfcloth {

struct ColliderSettings {
    /// Distance the cloth keeps from the surface, m (>= 0): contact when phi < thickness.
    float thickness = 0.005f;
    /// Coulomb friction coefficient (>= 0) against the collider's own velocity.
    float friction = 0.3f;
    /// Collider frame -> world over time; none: the collider is fixed in world space.
    std::optional<RigidTrack> motion;
    /// Shown by describe() ("sphere", a file name).
    std::string label = "collider";
};

/// Vertex contacts: every free vertex below phi = thickness is projected out along the
/// normalised gradient (queried in the collider's frame, rotated to world), and its tangential
/// motion over the substep relative to the collider is removed up to friction * push depth
/// (position-level Coulomb friction).
/// Vertices where |grad phi| ~ 0 (beyond a grid's narrow band) are left alone. Buffers for all
/// vertices are allocated here, once.
std::unique_ptr<Effect> makeVertexColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& settings);

} // namespace sdfcloth
