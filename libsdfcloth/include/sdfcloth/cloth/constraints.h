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

/// Dihedral-angle bending over a hinge (x0, x1: the shared edge; x2, x3: the opposite
/// corners), C = angle - restAngle (radians); compliance in rad/(N m) ... per unit "stiffness";
/// after Mueller et al. 2007, Appendix A.
Correction4 dihedralBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w, float restAngle,
                                      float compliance, float h);

/// The dihedral angle (radians, in [0, pi]; pi when flat) of a hinge, as the rest angle above.
float dihedralAngle(const std::array<Vec3f, 4>& x);

/// Isometric bending (Bergou et al. 2006): the constant symmetric 4x4 matrix Q of a hinge at
/// rest (stored as its 10 upper-triangle entries, row-major), valid for inextensible cloth.
std::array<float, 10> isometricBendingQ(const std::array<Vec3f, 4>& rest);

/// Isometric bending correction, C = 1/2 sum_ij Q_ij x_i . x_j (zero in the rest shape).
Correction4 isometricBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w,
                                       const std::array<float, 10>& q, float compliance, float h);

} // namespace sdfcloth
