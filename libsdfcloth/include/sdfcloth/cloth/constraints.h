// XPBD constraint kernels (Macklin et al. 2016; sub-stepped after Macklin et al. 2019): small
// stateless functions, positions and parameters in, corrections out (after Bender's PBD).
//
// With one iteration per substep the Lagrange multiplier starts every substep at zero, so no
// multiplier is carried: delta-lambda = -C / (sum_i w_i |grad_i C|^2 + alpha / h^2), where
// alpha is the compliance (inverse stiffness) and h the substep. Stiffness therefore does not
// depend on the substep count. A zero inverse mass (w = 0) means "does not move".
#pragma once

#include <sdfcloth/util/vec.h>

#include <array>

namespace sdfcloth {

/// Corrections for a two-vertex constraint, to be added to x0 and x1.
struct Correction2 {
    Vec3f dx0, dx1;
};
/// Corrections for a four-vertex constraint.
struct Correction4 {
    std::array<Vec3f, 4> dx;
};

/// Distance C = |x0 - x1| - rest (metres); compliance in m/N; h in s.
/// Zero corrections when both inverse masses are zero or the points coincide.
Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest, float compliance,
                               float h);

/// The same with the multiplier carried over several iterations of one substep (XPBD proper):
/// delta-lambda = (-C - alpha~ lambda) / (w0 + w1 + alpha~), and `lambda` (N s^2, start each
/// substep at 0) is advanced by it. The first iteration from lambda = 0 equals the function above.
Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest, float compliance,
                               float h, float& lambda);

/// Dihedral-angle bending over a hinge (x0, x1: the shared edge; x2, x3: the opposite
/// corners), C = dihedralAngle(x) - restAngle (radians); compliance in rad^2/(N m) (the
/// inverse of a stiffness in N m/rad^2); after Mueller et al. 2007, Appendix A, with the
/// gradient in a closed form that stays finite at flat hinges (see constraints.cpp). The angle
/// is unsigned, as in Appendix A: a hinge folded the other way by the same amount also has
/// C = 0. Zero corrections for a degenerate hinge (zero-length edge, zero-area triangle).
Correction4 dihedralBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w, float restAngle,
                                      float compliance, float h);

/// The dihedral angle (radians, in [0, pi]; pi when flat) of a hinge, as the rest angle above;
/// pi (flat) for a degenerate hinge.
float dihedralAngle(const std::array<Vec3f, 4>& x);

/// True when the hinge has no dihedral angle: a zero-length shared edge, or a triangle whose
/// corner at the edge has sine below 1e-7 (zero area, collinear or coincident corners). The
/// bending kernels give zero corrections for such a hinge; the model builder drops hinges that
/// are degenerate at rest, whose rest angle would be undefined.
bool isDegenerateHinge(const std::array<Vec3f, 4>& x);

/// Isometric bending (Bergou et al. 2006): the constant symmetric 4x4 matrix Q of a hinge at
/// rest (stored as its 10 upper-triangle entries, row-major: Q00 Q01 Q02 Q03 Q11 Q12 Q13 Q22
/// Q23 Q33), in 1/m^2, valid for inextensible cloth. Q = 3/(A0 + A1) K K^T with cotangent
/// weights K that depend only on the rest edge lengths; all zeros for a degenerate hinge.
std::array<float, 10> isometricBendingQ(const std::array<Vec3f, 4>& rest);

/// Isometric bending correction, C = 1/2 sum_ij Q_ij x_i . x_j (dimensionless, >= 0),
/// grad_i C = sum_j Q_ij x_j. C is zero exactly when the hinge is flat (Bergou's model assumes
/// a flat rest shape: a hinge folded at rest to dihedral angle theta has
/// C = 6 |e|^2 cos^2(theta/2) / (A0 + A1) there, and is pulled towards flat). The constraint
/// is C itself, so compliance is in 1/(N m). q must come from isometricBendingQ (rank one,
/// positive semi-definite): it is evaluated through its factor, which keeps C >= 0 and the
/// correction of a flat hinge zero despite the float rounding of the 10 entries.
Correction4 isometricBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w,
                                       const std::array<float, 10>& q, float compliance, float h);

} // namespace sdfcloth
