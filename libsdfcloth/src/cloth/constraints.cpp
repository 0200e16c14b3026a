// XPBD constraint kernels: distance, dihedral bending, isometric (quadratic) bending.
//
// The distance and dihedral kernels evaluate in double, as does the isometric model's rest
// matrix: double keeps the 0/0-prone quantities (lengths of nearly coincident points, angles of
// nearly flat hinges, cotangents of thin triangles) accurate enough that float inputs get
// float-accurate answers. The isometric correction, the costliest sweep after the chains, has
// no such quotient in its rank-one form and runs in float (constraints.h).
// Degenerate input (coincident points, zero-area triangles, all vertices pinned) gives zero
// corrections, never NaN: a solver must be able to pass any state through these.
#include <sdfcloth/cloth/constraints.h>

#include <cmath>

namespace {
constexpr double kPi = 3.14159265358979323846;
}

namespace sdfcloth {

namespace {

using namespace constraints_detail;

/// Below this sine of a triangle's angle at the shared edge, a hinge is treated as degenerate
/// (zero area or collinear): its normal, and so its angle and gradients, are undefined.
constexpr double kDegenerateSine = 1e-7;

/// Signed angle phi in (-pi, pi] from the perpendicular of x2 to that of x3 about the edge
/// x0 -> x1 (|phi| is the dihedral angle of the header, pi when flat), and its gradients.
/// Returns false for a degenerate hinge.
///
/// With e = x1 - x0 and N1 = e x (x2 - x0), N2 = e x (x3 - x0) (Mueller et al. 2007, Appendix
/// A, with p1 = x0 ... p4 = x3), n1 . n2 = cos(phi). Appendix A differentiates acos(n1 . n2);
/// that is 0/0 at flat hinges (the common rest shape), so the same gradient is evaluated in the
/// closed form of Bridson et al. 2003 instead, which is finite everywhere but for degenerate
/// triangles: an opposite corner moving along its triangle's normal turns the triangle about the
/// edge at 1/height radians per metre, and the edge vertices take the share of the lever given
/// by the corner's foot on the edge, t = (xk - x0) . e / |e|^2.
bool signedHingeAngle(const std::array<Vec3f, 4>& xf, double& phi, std::array<D3, 4>* grad)
{
    const D3 x0 = toD(xf[0]), x1 = toD(xf[1]), x2 = toD(xf[2]), x3 = toD(xf[3]);
    const D3 e = x1 - x0;
    const D3 r2 = x2 - x0, r3 = x3 - x0;
    const double e2 = norm2(e);
    const D3 n1 = cross(e, r2), n2 = cross(e, r3);
    const double n1s = norm2(n1), n2s = norm2(n2);
    // |N| = |e| |r| sin(angle at x0): compare the sine, so the test is scale-free.
    const double lim = kDegenerateSine * kDegenerateSine * e2;
    if (!(e2 > 0.0) || !(n1s > lim * norm2(r2)) || !(n2s > lim * norm2(r3))) return false;
    if (!std::isfinite(e2 + n1s + n2s)) return false;

    const double len = std::sqrt(e2);
    // N1 x N2 = e (e . (r2 x r3)) is parallel to e, so with N1 = |N1| e^ x r2^ (likewise N2):
    // N1 . N2 = |N1||N2| cos(phi) and (N1 x N2) . e^ = |N1||N2| sin(phi). atan2 keeps the angle
    // accurate near flat, where acos(n1 . n2) loses half the digits.
    const double sinPart = dot(cross(n1, n2), e) / len;
    const double cosPart = dot(n1, n2);
    phi = std::atan2(sinPart, cosPart);
    if (grad) {
        // d(phi)/d(x2) = -|e| N1 / |N1|^2 (turning x2's side towards x3 lowers phi),
        // d(phi)/d(x3) = +|e| N2 / |N2|^2.
        const D3 g2 = n1 * (-len / n1s);
        const D3 g3 = n2 * (len / n2s);
        const double t2 = dot(r2, e) / e2, t3 = dot(r3, e) / e2;
        (*grad)[2] = g2;
        (*grad)[3] = g3;
        (*grad)[0] = -(g2 * (1.0 - t2)) - g3 * (1.0 - t3);
        (*grad)[1] = -(g2 * t2) - g3 * t3;
    }
    return true;
}

/// cot of the angle between u and v (both from the same corner); false for a zero-area corner.
bool cotangent(const D3& u, const D3& v, double& cot)
{
    const double s = std::sqrt(norm2(cross(u, v)));
    const double c = dot(u, v);
    if (!(s > kDegenerateSine * std::sqrt(norm2(u) * norm2(v)))) return false;
    cot = c / s;
    return std::isfinite(cot);
}

/// Index of Q(i, j), i <= j, in the 10-entry upper triangle stored row-major.
constexpr int qIndex(int i, int j) { return i <= j ? i * 4 - i * (i - 1) / 2 + (j - i) : qIndex(j, i); }
static_assert(qIndex(0, 0) == 0 && qIndex(0, 3) == 3 && qIndex(1, 1) == 4 && qIndex(2, 2) == 7 &&
                  qIndex(3, 3) == 9 && qIndex(3, 2) == 8,
              "upper-triangle layout");

} // namespace

bool isDegenerateHinge(const std::array<Vec3f, 4>& x)
{
    double phi = 0.0;
    return !signedHingeAngle(x, phi, nullptr);
}

float dihedralAngle(const std::array<Vec3f, 4>& x)
{
    double phi = 0.0;
    // A degenerate hinge has no bend to measure: report it flat, so it is never "bent".
    if (!signedHingeAngle(x, phi, nullptr)) return float(kPi);
    return float(std::fabs(phi));
}

Correction4 dihedralBendingCorrection(const std::array<Vec3f, 4>& x, const std::array<float, 4>& w, float restAngle,
                                      float compliance, float h)
{
    double phi = 0.0;
    std::array<D3, 4> grad;
    if (!signedHingeAngle(x, phi, &grad)) return Correction4{};
    // angle = |phi|; its gradient is sign(phi) grad(phi). At phi = 0 or pi the unsigned angle
    // has a kink; either one-sided gradient is a valid direction there.
    const double s = phi < 0.0 ? -1.0 : 1.0;
    for (auto& g : grad) g = g * s;
    return applyXpbd(grad, w, std::fabs(phi) - double(restAngle), compliance, h);
}

std::array<float, 10> isometricBendingQ(const std::array<Vec3f, 4>& restF)
{
    // Hinge (a, b, c, d) = (x0, x1, x2, x3): triangles (a, b, c) and (a, b, d) share a-b.
    // In triangle (a, b, c) let h1 be the height of c over the edge line and m1 the unit
    // in-plane direction from the edge to c; with e = b - a, the foot of c is at
    // t = cot(A1) h1 / |e| from a, where A1 is the angle at a (and 1 - t = cot(B1) h1 / |e|,
    // B1 the angle at b). Writing c = (1 - t) a + t b + h1 m1 and dividing by h1:
    //     |e| m1 = (cot A1 + cot B1) c - cot B1 a - cot A1 b,
    // likewise |e| m2 for d. A flat hinge has m1 = -m2, so the weights
    //     K = (cot B1 + cot B2, cot A1 + cot A2, -(cot A1 + cot B1), -(cot A2 + cot B2))
    // give sum_i K_i x_i = -|e| (m1 + m2) = 0. (Bergou et al. 2006 write the same vector as
    // (c01 + c04, c02 + c03, -c01 - c02, -c03 - c04) with c01 = cot B1, c02 = cot A1,
    // c03 = cot A2, c04 = cot B2.) Folded isometrically to a dihedral angle theta,
    // |sum K_i x_i| = 2 |e| cos(theta / 2), so C = 6 |e|^2 cos^2(theta / 2) / (A1 + A2).
    const D3 a = toD(restF[0]), b = toD(restF[1]), c = toD(restF[2]), d = toD(restF[3]);
    double cotA1, cotB1, cotA2, cotB2;
    if (!cotangent(b - a, c - a, cotA1) || !cotangent(a - b, c - b, cotB1) || !cotangent(b - a, d - a, cotA2) ||
        !cotangent(a - b, d - b, cotB2))
        return {}; // degenerate: no bending energy (and zero corrections)
    const double area1 = 0.5 * std::sqrt(norm2(cross(b - a, c - a)));
    const double area2 = 0.5 * std::sqrt(norm2(cross(b - a, d - a)));
    const double k[4] = {cotB1 + cotB2, cotA1 + cotA2, -(cotA1 + cotB1), -(cotA2 + cotB2)};
    const double scale = 3.0 / (area1 + area2);
    std::array<float, 10> q{};
    for (int i = 0; i < 4; ++i)
        for (int j = i; j < 4; ++j) q[qIndex(i, j)] = float(scale * k[i] * k[j]);
    for (float v : q)
        if (!std::isfinite(v)) return {};
    return q;
}

std::array<float, 4> isometricBendingFactor(const std::array<float, 10>& q)
{
    int j = 0;
    for (int i = 1; i < 4; ++i)
        if (q[qIndex(i, i)] > q[qIndex(j, j)]) j = i;
    const double qjj = q[qIndex(j, j)];
    if (!(qjj > 0.0) || !std::isfinite(qjj)) return {};
    const double inv = 1.0 / std::sqrt(qjj);
    std::array<float, 4> k;
    for (int i = 0; i < 4; ++i) k[i] = float(double(q[qIndex(i, j)]) * inv); // column j / sqrt(Q_jj)
    return k;
}

Correction4 isometricBendingCorrection(const std::array<Vec3f, 4>& xf, const std::array<float, 4>& w,
                                       const std::array<float, 10>& q, float compliance, float h)
{
    // Q = k k^T (k = sqrt(3 / (A0 + A1)) K) is rank one, so C = 1/2 |sum_i k_i x_i|^2 and
    // grad_i C = k_i sum_j k_j x_j: the same values as 1/2 sum_ij Q_ij x_i . x_j and
    // sum_j Q_ij x_j, but evaluated through the factor. Rounding the 10 entries to float breaks
    // the rank-one structure: x^T Q x of the rounded matrix is neither zero at flat nor
    // non-negative, and the step C grad C / |grad C|^2 of that noise is as long as the hinge.
    // Through the factor the noise in sum_j k_j x_j stays ~1e-7 |k| |x|, and so does the step.
    const std::array<float, 4> k = isometricBendingFactor(q);
    if (!(k[0] != 0.f || k[1] != 0.f || k[2] != 0.f || k[3] != 0.f)) return Correction4{};
    return isometricBendingCorrection(xf, w, k, compliance, h);
}

} // namespace sdfcloth
