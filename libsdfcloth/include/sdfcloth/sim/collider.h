// A collider: any Sdf (baked grid or analytic shape), optionally moving along a keyframed rigid
// path, with contacts at vertices and inside edges and faces (contact/contact.h) and one of
// three contact responses (contact/response.h, method.md sections 2-3).
#pragma once

#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/contact/response.h>
#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/sim/effect.h>
#include <sdfcloth/sim/keyframes.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace sdfcloth {

/// A collider's settings: how it finds contacts (ContactDetectSettings, nested) and how it
/// answers them. The scene's collider keys write into this type (scene/scene.h).
struct ColliderSettings {
    /// Which elements make contacts, the closest-point search, culling, the thickness shell,
    /// the margin, the element slack and continuous collision ("pbd" and "split" only: a vertex
    /// that moved more than the thickness in a substep is swept along its motion and stopped at
    /// the shell, and an edge or face whose corner moved that far and that is not in contact at
    /// its end is swept too, so a fast cloth cannot tunnel through a thin solid, not even one
    /// that passes between its vertices; it costs nothing for slower vertices and elements).
    ContactDetectSettings detect;
    /// Coulomb coefficients (>= 0; "static_friction", "dynamic_friction") against the
    /// collider's own velocity. Static friction holds a contact whose tangential speed change
    /// is within staticFriction * normal change; beyond that, dynamicFriction removes
    /// dynamicFriction * normal change of tangential speed.
    float staticFriction = 0.3f;
    float dynamicFriction = 0.3f;
    ContactResponse response = ContactResponse::Split;
    /// Most speed, m/s (> 0; infinity: no cap; "max_depenetration_speed"), at which a contact
    /// point that was already deeper inside the solid than the thickness (phi < -thickness) at
    /// the substep's start is moved out along the normal: recovery, not a landing. The position
    /// projection ("pbd", "split") and the split response's landing each move such a point out
    /// by at most this * h less what it already moved out this substep; the rest of the depth
    /// waits for the next substeps (PhysX's maxDepenetrationVelocity). Landing contacts
    /// (outside at the substep's start) are never capped: their push is what stops them, and
    /// neither are shallow ones. Why the threshold is -thickness and what the cap prevents:
    /// docs/method.md, "Depenetration".
    float maxDepenetrationSpeed = 1.f;
    /// Collider frame -> world over time; none: the collider is fixed in world space.
    std::optional<RigidTrack> motion;
    /// Shown by describe() ("sphere", a file name).
    std::string label = "collider";

    /// The first field out of its range (the detection's keys, then "static_friction",
    /// "dynamic_friction", "max_depenetration_speed"); none when all are in range.
    SettingCheck check() const;
    /// Throws ValueError ("collider: <key>: <problem>") for check()'s issue.
    void validate() const;
};

/// What a collider saw in its most recent detection (the last substep of the last step).
struct ColliderStats {
    ContactDetectStats detect;   ///< counts per contact kind, searched and culled elements
    std::size_t overflow = 0;    ///< contacts dropped because maxContacts was reached
    float maxPenetration = 0.f;  ///< m, max over contacts of max(0, thickness - phi)
    float meanPenetration = 0.f; ///< m, mean of the same over the contacts
    /// Totals since the start of the run.
    std::size_t overflowTotal = 0;
    std::size_t detections = 0;
    /// Contact responses (projection or landing) that ColliderSettings::maxDepenetrationSpeed
    /// held back, since the start of the run.
    std::size_t depenetrationCappedTotal = 0;
    /// Wall time in this collider since the start of the run, s (steady_clock, two reads per
    /// phase call): detect = the frame mapping, continuous sweep and ContactDetector::detect;
    /// respond = the responses. Timing, not state: checkpoints store 0 and a restore keeps the
    /// running process's own totals.
    double detectSecondsTotal = 0.0, respondSecondsTotal = 0.0;
};

/// The collider effect. By response:
///  - "pbd": Constraints phase. Positions projected with eq. 4, position-level friction.
///  - "velocity": Velocities phase only. Eq. 4's correction added to the velocities, positions
///    never projected (the paper's baseline).
///  - "split": both. Positions projected as for "pbd" (so stiff cloth cannot pull a contact
///    into the solid), then, after the solver's velocity update, eq. 5 on the same contacts:
///    the normal velocity the projection left at each contact point, which is what makes PBD
///    contacts jitter, is replaced by -C/h (C linearised at the projected positions), with
///    Coulomb friction, applied to the velocity and, times h, to the position (so it acts on
///    this substep's motion, as position friction does). Where a point is still below the
///    shell (C < 0) the landing part of that velocity, -C/h n, is applied as the position
///    change it stands for (-C n) instead of being stored in the velocity: the point ends the next substep at
///    the same place, and the state's velocity remains the cloth's motion (a stored landing
///    velocity would also launch the point off the surface after it lands). Detection runs
///    once per substep.
class ColliderEffect : public Effect {
public:
    /// The collider's shape, in its own frame.
    virtual const Sdf& sdf() const = 0;
    virtual const ColliderSettings& settings() const = 0;
    /// Collider frame -> world at time t (identity when the collider does not move).
    virtual RigidTransform transformAt(double t) const = 0;
    /// Adds a key after the last of the collider's motion (a host driving it; a collider with
    /// none gets a track of this key, interpolated by the default RigidTrackSettings). The
    /// motion seen by substeps up to the key's time changes: call it before stepping past the
    /// last key. RigidTrack::append's ValueError, the motion unchanged, for a key it refuses.
    virtual void appendMotionKey(const RigidKey& key) = 0;
    /// Replaces the collider's shape (in its own frame) from the next substep on (a host
    /// swapping a deforming body's grid frame by frame): the field jumps there, and the
    /// detector forgets what only the old field showed (ContactDetector::fieldChanged).
    /// ValueError for a null sdf.
    virtual void setSdf(SdfPtr sdf) = 0;
    virtual ColliderStats stats() const = 0;
};

/// Builds a collider for `model` (buffers sized once here). Throws ValueError for a null sdf
/// or an out-of-range setting.
std::unique_ptr<ColliderEffect> makeColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& settings);

/// The collider: vertex contacts and the "pbd" response (position projection along
/// the normalised gradient, position-level friction). Same as makeColliderEffect with
/// contacts = Vertex, response = Pbd.
std::unique_ptr<ColliderEffect> makeVertexColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& settings);

} // namespace sdfcloth
