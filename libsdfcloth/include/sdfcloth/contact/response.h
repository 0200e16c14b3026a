// Contact responses as small stateless functions (method.md sections 2-3): inputs in,
// corrections out. The collider effect (sim/collider.h) applies them to a ContactBuffer.
#pragma once

#include <sdfcloth/util/vec.h>

namespace sdfcloth {

enum class ContactResponse {
    /// Standard PBD: project C(p) = phi(p) - thickness on positions with eq. 4; the velocity
    /// follows from the position change.
    Pbd,
    /// The paper's "previous method" (its Fig. 2): eq. 4's correction added as a velocity,
    /// v_j += dx_j / h; the incoming normal velocity is kept (the baseline that jitters).
    Velocity,
    /// The paper's method (eq. 5): the normal part of the contact point's velocity becomes
    /// -C / h where it would otherwise end the substep below the shell, and, for a point just
    /// projected onto the shell, whatever its sign (the projection's own velocity is the
    /// jitter); tangential part kept. The collider applies it after a PBD projection of the
    /// same contacts (sim/collider.h).
    Split,
};
/// "pbd", "velocity", "split".
const char* toString(ContactResponse r);

/// Eq. 4's per-vertex scale: s_j = w_j m_j^-1 / sum_i w_i^2 m_i^-1 for the `count` (1..3)
/// vertices of a contact, so that moving vertex j by s_j * d moves the contact point
/// p = sum w_i x_i by exactly d. Returns false (s all 0) when no vertex can move.
bool contactScales(const float* w, const float* invMass, int count, float* s);

/// Eq. 4: the position change of the contact point that cancels C = phi - thickness along n
/// (unit): -C n when C < 0, else zero. Vertex j moves by s_j times this.
inline Vec3f pbdPointCorrection(float C, const Vec3f& n) { return C < 0.f ? n * -C : Vec3f{}; }

/// The velocity change of the contact point for the "velocity" response: the eq. 4
/// correction divided by h (h > 0).
inline Vec3f velocityPointChange(float C, const Vec3f& n, float h) { return pbdPointCorrection(C, n) / h; }

/// Coulomb friction parameters of a contact.
struct Friction {
    float staticCoefficient = 0.f;  ///< >= 0
    float dynamicCoefficient = 0.f; ///< >= 0
};

/// Eq. 5 with friction. v: the contact point's velocity; n: unit normal; C = phi - thickness;
/// vSurface: the collider surface's velocity at the point (zero when static).
/// Where v.n < -C / h (the point would end the substep below the shell), returns the change
/// that makes the normal part exactly -C / h (relative to the surface), with the tangential
/// velocity relative to the surface removed up to mu_s * |dv_n| (static: all of it) or
/// reduced by mu_d * |dv_n| (dynamic), dv_n counting only the real normal change (not the
/// landing part below). Elsewhere (separating, or landing above the shell) returns zero and
/// sets *applied = false.
/// *landing (optional) receives the part of the change that only carries a point below the
/// shell back onto it, max(0, -C / h) n: a velocity for one position update, not motion of the
/// cloth. Kept, it would launch the point off the surface after it lands (a bounce of
/// restitution one for every penetration); the collider applies it as a position change.
/// projected: the point was just projected onto the shell (the collider's "split" does that
/// first); then its normal velocity is what the projection left, an artifact that carries it
/// off the surface again (the jitter), and it is replaced whatever its sign.
/// *frictionPart (optional) receives the friction part of the change (tangential). Velocity
/// friction alone acts from the next substep on: a point held on the shell would slide the
/// substep's tangential motion (g h^2 sin(slope) at rest) before it sticks. The collider also
/// applies this part, times h, to the position, which makes it Coulomb friction on the
/// substep's own motion, as position-level friction is.
Vec3f splitPointChange(const Vec3f& v, const Vec3f& n, float C, float h, const Vec3f& vSurface,
                       const Friction& friction, bool* applied = nullptr, Vec3f* landing = nullptr,
                       bool projected = false, Vec3f* frictionPart = nullptr);

/// Velocity-level Coulomb friction for a normal velocity change of magnitude dvNormal >= 0:
/// the change of the relative tangential velocity vtRel (perpendicular to the normal).
Vec3f frictionChange(const Vec3f& vtRel, float dvNormal, const Friction& friction);

} // namespace sdfcloth
