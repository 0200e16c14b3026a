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
#include <cmath>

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
inline Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest,
                                      float compliance, float h);

/// The same with the multiplier carried over several iterations of one substep (XPBD proper):
/// delta-lambda = (-C - alpha~ lambda) / (w0 + w1 + alpha~), and `lambda` (N s^2, start each
/// substep at 0) is advanced by it. The first iteration from lambda = 0 equals the function above.
inline Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest,
                                      float compliance, float h, float& lambda);

/// Strain limit (Provot 1995): the inequality C = |x0 - x1| - (1 + maxStrain) rest <= 0
/// (metres; maxStrain a fraction, 0.08 = 8 %), projected rigidly where violated:
/// dx0 = -w0 / (w0 + w1) C n, dx1 = +w1 / (w0 + w1) C n, n = (x0 - x1) / |x0 - x1|.
/// Returns false, leaving *out alone, where there is nothing to do: C <= 0, both inverse
/// masses zero, or a non-finite input or result.
inline bool strainLimitCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest, float maxStrain,
                                  Correction2* out);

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

/// The factor k (1/m) of an isometricBendingQ matrix, Q = k k^T: column j of Q over
/// sqrt(Q_jj), for the largest diagonal entry Q_jj (the column least hurt by the entries' float
/// rounding), evaluated in double and rounded to float. All zeros for a degenerate hinge (q all
/// zeros). A hinge's factor is constant: computed once, it spares every correction a square
/// root and a division.
std::array<float, 4> isometricBendingFactor(const std::array<float, 10>& q);

/// The correction above through the factor: C = 1/2 |v|^2 with v = sum_i k_i (x_i - x_0),
/// grad_i C = k_i v, so dx_i = -w_i k_i v C / (|v|^2 sum_j w_j k_j^2 + alpha / h^2). Bitwise
/// the same as the correction from q when k = isometricBendingFactor(q). Evaluated in float:
/// the rank-one form has no cancelling quotient (at alpha = 0 the step is -v / (2 sum_j w_j
/// k_j^2) whatever |v|), so float keeps float inputs' accuracy, at half the cost of double.
inline Correction4 isometricBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w,
                                              const std::array<float, 4>& k, float compliance, float h);

// ---- Inline definitions: the kernels a solver sweep calls per constraint -------------------

namespace constraints_detail {

/// Double-precision 3-vectors for the kernels (see constraints.cpp for why double).
struct D3 {
    double x = 0, y = 0, z = 0;
};
inline D3 toD(const Vec3f& v) { return {v.x, v.y, v.z}; }
inline Vec3f toF(const D3& v) { return {float(v.x), float(v.y), float(v.z)}; }
inline D3 operator+(const D3& a, const D3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline D3 operator-(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline D3 operator-(const D3& a) { return {-a.x, -a.y, -a.z}; }
inline D3 operator*(const D3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline D3 operator*(double s, const D3& a) { return a * s; }
inline double dot(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline D3 cross(const D3& a, const D3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(const D3& a) { return dot(a, a); }

/// alpha~ = alpha / h^2, the compliance of one substep. A zero compliance stays exactly zero
/// (so h = 0 cannot make 0/0); h <= 0 with a positive compliance means "infinitely soft".
inline double alphaTilde(float compliance, float h)
{
    if (!(compliance > 0.f)) return 0.0;
    if (!(h > 0.f)) return INFINITY;
    return double(compliance) / (double(h) * double(h));
}

/// The XPBD step of a four-vertex constraint of value c and gradients grad (no multiplier
/// carried): dx_i = -w_i grad_i c / (sum_j w_j |grad_j|^2 + alpha~). Zero on a non-finite input
/// or output.
inline Correction4 applyXpbd(const std::array<D3, 4>& grad, const std::array<float, 4>& w, double c, float compliance,
                             float h)
{
    Correction4 out{};
    double denom = alphaTilde(compliance, h);
    for (int i = 0; i < 4; ++i) denom += double(w[i]) * norm2(grad[i]);
    if (!(denom > 0.0) || !std::isfinite(denom) || !std::isfinite(c)) return out;
    const double dLambda = -c / denom;
    for (int i = 0; i < 4; ++i) out.dx[i] = toF(grad[i] * (double(w[i]) * dLambda));
    for (int i = 0; i < 4; ++i)
        if (!isFinite(out.dx[i])) return Correction4{};
    return out;
}

} // namespace constraints_detail

inline Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest,
                                      float compliance, float h, float& lambda)
{
    using namespace constraints_detail;
    const D3 d = toD(x0) - toD(x1);
    const double len = std::sqrt(norm2(d));
    const double at = alphaTilde(compliance, h);
    const double denom = double(w0) + double(w1) + at;
    // Coincident points have no direction to push along; a later substep (or another
    // constraint) separates them.
    if (!(len > 0.0) || !(denom > 0.0) || !std::isfinite(denom) || !std::isfinite(len)) return {};
    const D3 n = d * (1.0 / len); // grad_0 C = n, grad_1 C = -n
    const double dLambda = (-(len - double(rest)) - at * double(lambda)) / denom;
    Correction2 out{toF(n * (double(w0) * dLambda)), toF(n * (-double(w1) * dLambda))};
    if (!isFinite(out.dx0) || !isFinite(out.dx1)) return {};
    lambda = float(double(lambda) + dLambda);
    return out;
}

inline Correction2 distanceCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest,
                                      float compliance, float h)
{
    float lambda = 0.f; // a single iteration: the multiplier starts, and ends, here
    return distanceCorrection(x0, x1, w0, w1, rest, compliance, h, lambda);
}

inline bool strainLimitCorrection(const Vec3f& x0, const Vec3f& x1, float w0, float w1, float rest, float maxStrain,
                                  Correction2* out)
{
    using namespace constraints_detail;
    const D3 d = toD(x0) - toD(x1);
    const double len2 = norm2(d);
    const double limit = (1.0 + double(maxStrain)) * double(rest);
    // Most edges are within the limit: they cost one squared length and no square root.
    if (!(len2 > limit * limit)) return false;
    const double len = std::sqrt(len2);
    const double wSum = double(w0) + double(w1);
    if (!(wSum > 0.0) || !std::isfinite(len)) return false;
    const D3 n = d * ((len - limit) / (len * wSum));
    const Correction2 c{toF(n * -double(w0)), toF(n * double(w1))};
    if (!isFinite(c.dx0) || !isFinite(c.dx1)) return false;
    *out = c;
    return true;
}

inline Correction4 isometricBendingCorrection(const std::array<Vec3f, 4>& xf, const std::array<float, 4>& w,
                                              const std::array<float, 4>& k, float compliance, float h)
{
    // sum_i k_i = 0 up to rounding (Q annihilates translations); positions relative to x0 keep
    // that rounding from growing with the distance to the origin.
    const Vec3f& a = xf[0];
    const float vx = (xf[1].x - a.x) * k[1] + (xf[2].x - a.x) * k[2] + (xf[3].x - a.x) * k[3];
    const float vy = (xf[1].y - a.y) * k[1] + (xf[2].y - a.y) * k[2] + (xf[3].y - a.y) * k[3];
    const float vz = (xf[1].z - a.z) * k[1] + (xf[2].z - a.z) * k[2] + (xf[3].z - a.z) * k[3];
    const float v2 = vx * vx + vy * vy + vz * vz;
    const float wk2 = w[0] * k[0] * k[0] + w[1] * k[1] * k[1] + w[2] * k[2] * k[2] + w[3] * k[3] * k[3];
    const float at = !(compliance > 0.f) ? 0.f : !(h > 0.f) ? INFINITY : compliance / (h * h);
    const float denom = v2 * wk2 + at;
    const float dLambda = -0.5f * v2 / denom; // -C / denom
    // Finite, positive denom (an infinite one: infinitely soft, or an infinite weight) and
    // finite v (a NaN fails every test); then every output is finite but for an overflow.
    const float reach = std::fabs(dLambda) * (std::fabs(vx) + std::fabs(vy) + std::fabs(vz));
    if (!(denom > 0.f) || !(denom < INFINITY) || !(reach < 1e30f)) return Correction4{};
    Correction4 out;
    for (int i = 0; i < 4; ++i) {
        const float f = w[i] * k[i] * dLambda;
        out.dx[i] = Vec3f{vx * f, vy * f, vz * f};
    }
    return out;
}

} // namespace sdfcloth
