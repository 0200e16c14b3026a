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

struct ColliderSettings {
    /// Distance the cloth keeps from the surface, m (>= 0): contact when phi < thickness.
    float thickness = 0.005f;
    /// Coulomb coefficients (>= 0) against the collider's own velocity. Static friction holds a
    /// contact whose tangential speed change is within staticFriction * normal change; beyond
    /// that, dynamicFriction removes dynamicFriction * normal change of tangential speed.
    float staticFriction = 0.3f;
    float dynamicFriction = 0.3f;
    /// Which elements make contacts, and how the closest point inside edges and faces is found.
    ContactSet contacts = ContactSet::VertexEdgeFace;
    ClosestPointSettings search;
    /// Edge and face contacts hold the cloth at thickness * (1 - elementSlack) instead of at
    /// thickness (dimensionless, in [0, 1)). Over a smooth solid a flat triangle dips into the
    /// shell between its vertices by its sagitta (L^2 / 8R: 0.26 mm for 2.5 cm cells on a
    /// 0.3 m sphere); contacts there would lift the vertices off their own contacts every
    /// substep and fight them (measured: 20x the resting motion of vertex contacts alone).
    /// With the slack they engage only where the solid reaches in between the vertices by more
    /// than that (a rod, a box edge, a cone tip), and the true surface stays thickness *
    /// (1 - elementSlack) away.
    float elementSlack = 0.1f;
    /// Continuous collision ("pbd" and "split"): a vertex that moved more than the thickness in
    /// a substep is swept along its motion and stopped at the shell, and an edge or face (with
    /// those contacts) whose corner moved that far and that is not in contact at its end is
    /// swept too (ContactDetectSettings::continuous: a contact against the tangent plane where
    /// it first reached the shell between its corners), so a fast cloth cannot tunnel through
    /// a thin solid, not even one that passes between its vertices. Costs nothing for slower
    /// vertices and elements.
    bool continuous = true;
    /// Skip edges and faces whose bounding sphere cannot reach the thickness shell.
    bool culling = true;
    /// Start each edge's and face's search also from where it ended at the previous detection
    /// (ContactDetectSettings::warmStart); kept in checkpoints.
    bool warmStart = true;
    /// Speculative distance, m (>= 0): elements within thickness + margin are contact
    /// candidates. Only the velocity responses use candidates above the shell (a point about to
    /// cross it this substep is slowed to land on it).
    float margin = 0.f;
    /// Contacts kept per detection (0: no limit, the buffer holds every element). When more are
    /// found, the first maxContacts in the deterministic order are kept and the rest counted in
    /// ColliderStats::overflow.
    std::size_t maxContacts = 0;
    ContactResponse response = ContactResponse::Split;
    /// Most speed, m/s (> 0; infinity: no cap), at which a contact point that was already
    /// deeper inside the solid than the thickness (phi < -thickness) at the substep's start is
    /// moved out along the normal: recovery, not a landing. (Threshold -thickness, not 0: with
    /// 0 the cap also held back the face contacts of a mat resting on cone tips, whose tips
    /// poke a few mm into the triangles, and the hard case "spikes" failed.) The position projection ("pbd", "split") and the split
    /// response's landing each move such a point out by at most this * h less what it already
    /// moved out this substep; the rest of the depth waits for the next substeps (PhysX's
    /// maxDepenetrationVelocity). Without it a cloth pushed out of a sphere from 0.3 m deep in
    /// one go was stretched ~2.5x along the diverging normals and left at 43-72 m/s; at 1 m/s
    /// it comes out in 0.3 s with its constraints keeping up. Landing contacts (outside at the
    /// substep's start) are never capped: their push is what stops them, and neither are shallow ones.
    float maxDepenetrationSpeed = 1.f;
    /// Collider frame -> world over time; none: the collider is fixed in world space.
    std::optional<RigidTrack> motion;
    /// Shown by describe() ("sphere", a file name).
    std::string label = "collider";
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
///    Coulomb friction at the velocity level. Where a point is still below the shell (C < 0)
///    the landing part of that velocity, -C/h n, is applied as the position change it stands
///    for (-C n) instead of being stored in the velocity: the point ends the next substep at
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
