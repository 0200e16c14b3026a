// Continuous collision against the contact shell phi = thickness, by conservative advancement:
// each step advances by (phi - thickness) / (gradientBound * |motion|) of the motion, which
// cannot skip past the shell. The collider sweeps fast vertices with sweepPointToShell; the
// ContactDetector sweeps fast edges and faces (contact.h) with the same limits.
#pragma once

#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/util/vec.h>

namespace sdfcloth {

/// Steps at most per sweep, and the distance to the shell, times the thickness, at which a
/// sweep counts as arrived (an element sweep: at least 1 um, for a zero thickness).
constexpr int kSweepSteps = 64;
constexpr float kSweepTolerance = 0.05f;

/// One point's sweep from a by `motion` (|motion| = len > thickness, m) towards the shell
/// phi = thickness, with `gradientBound` the Sdf's (Sdf::gradientBound). True when it arrives
/// from outside, moving in (motion . grad < 0): *t is the fraction of the motion taken and
/// *grad the gradient there. False when it starts in contact (phi < thickness: the discrete
/// contacts hold it) or does not arrive. A point within the tolerance of the shell but moving
/// out (one the projection left on the shell, lifting off) has not arrived: stopping it there
/// would hold it to the surface while the cloth pulls it away, for as long as it moves more
/// than the thickness per substep. The Sdf and an SdfReader of it give the same bits.
bool sweepPointToShell(const Sdf& sdf, const Vec3f& a, const Vec3f& motion, float len, float thickness,
                       float gradientBound, float* t, Vec3f* grad);
bool sweepPointToShell(SdfReader& sdf, const Vec3f& a, const Vec3f& motion, float len, float thickness,
                       float gradientBound, float* t, Vec3f* grad);

} // namespace sdfcloth
