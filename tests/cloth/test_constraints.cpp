// XPBD constraint kernels against their definitions: exact projection, mass weighting,
// momentum conservation, compliance, gradients against finite differences, degenerate input.
#include <sdfcloth/cloth/constraints.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace sdfcloth;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Hinge = std::array<Vec3f, 4>;

double dlen(const Vec3f& a) { return std::sqrt(double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z); }

Vec3f randomVec(std::mt19937& rng, float s)
{
    std::uniform_real_distribution<float> u(-s, s);
    return {u(rng), u(rng), u(rng)};
}

/// A hinge with edge x0-x1 on the z axis, x2 in the xz half-plane x > 0 and x3 at `theta`
/// (radians) from x2 about the edge: the dihedral angle is theta by construction.
Hinge hingeAt(double theta, float z2 = 0.3f, float z3 = 0.6f, float d2 = 0.7f, float d3 = 0.9f)
{
    return {Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{d2, 0, z2},
            Vec3f{float(d3 * std::cos(theta)), float(d3 * std::sin(theta)), z3}};
}

/// Rotates and translates a hinge rigidly.
Hinge rigid(const Hinge& h, double angle, const Vec3f& t)
{
    const double c = std::cos(angle), s = std::sin(angle);
    Hinge out;
    for (int i = 0; i < 4; ++i) {
        const Vec3f p = h[i];
        // about the axis (1, 1, 1)/sqrt(3) via Rodrigues
        const double k[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
        const double v[3] = {p.x, p.y, p.z};
        const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
        const double kxv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
        double r[3];
        for (int a = 0; a < 3; ++a) r[a] = v[a] * c + kxv[a] * s + k[a] * kv * (1 - c);
        out[i] = Vec3f{float(r[0]), float(r[1]), float(r[2])} + t;
    }
    return out;
}

double qEntry(const std::array<float, 10>& q, int i, int j)
{
    if (i > j) std::swap(i, j);
    static const int start[4] = {0, 4, 7, 9};
    return q[start[i] + (j - i)];
}

/// C = 1/2 sum_ij Q_ij x_i . x_j, independent of the kernel, in double.
double isometricC(const Hinge& x, const std::array<float, 10>& q)
{
    double c = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            c += 0.5 * qEntry(q, i, j) *
                 (double(x[i].x) * x[j].x + double(x[i].y) * x[j].y + double(x[i].z) * x[j].z);
    return c;
}

/// With w = 1 and compliance 0 the kernel returns dx_i = -C g_i / |g|^2, so the gradient it
/// used is g = -C dx / |dx|^2. Recovering it tests the gradient the kernel actually applies.
std::array<Vec3f, 4> recoveredGradient(const Correction4& d, double c)
{
    double n2 = 0;
    for (const Vec3f& v : d.dx) n2 += dlen(v) * dlen(v);
    std::array<Vec3f, 4> g;
    for (int i = 0; i < 4; ++i) g[i] = d.dx[i] * float(-c / n2);
    return g;
}

template <class F> std::array<Vec3f, 4> finiteDifference(const Hinge& x, F&& f, float eps = 1e-3f)
{
    std::array<Vec3f, 4> g;
    for (int i = 0; i < 4; ++i)
        for (int a = 0; a < 3; ++a) {
            Hinge p = x, m = x;
            p[i][a] += eps;
            m[i][a] -= eps;
            g[i][a] = float((f(p) - f(m)) / (2.0 * eps));
        }
    return g;
}

void expectNear(const std::array<Vec3f, 4>& a, const std::array<Vec3f, 4>& b, float tol)
{
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[i][k], b[i][k], tol) << "vertex " << i << " axis " << k;
}

bool allZero(const Correction4& d)
{
    for (const Vec3f& v : d.dx)
        if (v != Vec3f{}) return false;
    return true;
}

const std::array<float, 4> kUnit{1, 1, 1, 1};

} // namespace

// ---- distance ----------------------------------------------------------------------------

TEST(Distance, RigidProjectionReachesRestLengthExactly)
{
    std::mt19937 rng(1);
    for (int t = 0; t < 200; ++t) {
        const Vec3f a = randomVec(rng, 2), b = randomVec(rng, 2);
        const float w0 = 0.1f + float(rng() % 100) / 10.f, w1 = 0.1f + float(rng() % 100) / 10.f;
        const float rest = 0.05f + float(rng() % 100) / 50.f;
        const Correction2 d = distanceCorrection(a, b, w0, w1, rest, 0.f, 1.f / 60.f);
        const Vec3f a2 = a + d.dx0, b2 = b + d.dx1;
        EXPECT_NEAR(dlen(a2 - b2), rest, 2e-6 * (1 + rest));
        // Momentum: m0 dx0 + m1 dx1 = 0 with m = 1/w.
        const Vec3f p = d.dx0 / w0 + d.dx1 / w1;
        EXPECT_LT(dlen(p), 1e-5 * (dlen(d.dx0) / w0 + 1e-6));
        // Both move along the line between them (no rotation).
        EXPECT_LT(dlen(cross(d.dx0, a - b)), 1e-5 * dlen(d.dx0) * dlen(a - b) + 1e-9);
    }
}

TEST(Distance, SplitsByInverseMass)
{
    const Vec3f a{0, 0, 0}, b{2, 0, 0};
    const Correction2 pinned = distanceCorrection(a, b, 0.f, 1.f, 1.f, 0.f, 0.01f);
    EXPECT_EQ(pinned.dx0, (Vec3f{0, 0, 0}));
    EXPECT_FLOAT_EQ(pinned.dx1.x, -1.f);
    // w0 = 3 w1: vertex 0 takes 3/4 of the 1 m correction.
    const Correction2 d = distanceCorrection(a, b, 3.f, 1.f, 1.f, 0.f, 0.01f);
    EXPECT_FLOAT_EQ(d.dx0.x, 0.75f);
    EXPECT_FLOAT_EQ(d.dx1.x, -0.25f);
    // Compressed: pushes apart.
    const Correction2 c = distanceCorrection(a, b, 1.f, 1.f, 3.f, 0.f, 0.01f);
    EXPECT_FLOAT_EQ(c.dx0.x, -0.5f);
    EXPECT_FLOAT_EQ(c.dx1.x, 0.5f);
}

TEST(Distance, CompliantCorrectionMagnitude)
{
    // |dx0| + |dx1| = |C| (w0 + w1) / (w0 + w1 + alpha / h^2).
    const Vec3f a{0.1f, 0.2f, 0.3f}, b{1.1f, 0.7f, -0.2f};
    const float w0 = 2.f, w1 = 0.5f, rest = 0.4f, h = 1.f / 200.f;
    const double c = dlen(a - b) - rest;
    for (float alpha : {0.f, 1e-6f, 1e-5f, 1e-4f, 1e-2f}) {
        const Correction2 d = distanceCorrection(a, b, w0, w1, rest, alpha, h);
        const double w = w0 + w1;
        const double expected = c * w / (w + alpha / (double(h) * h));
        EXPECT_NEAR(dlen(d.dx0) + dlen(d.dx1), expected, 1e-6 * c) << "alpha " << alpha;
        EXPECT_NEAR(dlen(d.dx0) / dlen(d.dx1), w0 / w1, 1e-5);
    }
}

TEST(StrainLimit, PullsAnOverlongEdgeToTheLimitAndLeavesTheRestAlone)
{
    std::mt19937 rng(4);
    int pulled = 0;
    for (int t = 0; t < 400; ++t) {
        const Vec3f a = randomVec(rng, 1), b = randomVec(rng, 1);
        const float w0 = float(rng() % 100) / 10.f, w1 = 0.1f + float(rng() % 100) / 10.f;
        const float rest = 0.05f + float(rng() % 100) / 50.f, maxStrain = 0.01f + float(rng() % 50) / 100.f;
        const double limit = (1.0 + maxStrain) * rest, len = dlen(a - b);
        Correction2 d{Vec3f{7, 7, 7}, Vec3f{7, 7, 7}};
        const bool moved = strainLimitCorrection(a, b, w0, w1, rest, maxStrain, &d);
        if (len <= limit) {
            // Within the limit: nothing to do, *out untouched.
            EXPECT_FALSE(moved) << "len " << len << " limit " << limit;
            EXPECT_EQ(d.dx0, (Vec3f{7, 7, 7}));
            continue;
        }
        ++pulled;
        ASSERT_TRUE(moved);
        EXPECT_NEAR(dlen((a + d.dx0) - (b + d.dx1)), limit, 4e-6 * (1 + limit));
        // Split by inverse mass along the edge (a pinned end, w0 = 0, stays).
        EXPECT_LT(dlen(d.dx0 * w1 + d.dx1 * w0), 1e-5 * (dlen(d.dx1) + 1e-6));
        EXPECT_LT(dlen(cross(d.dx1, a - b)), 1e-5 * dlen(d.dx1) * dlen(a - b) + 1e-9);
        if (w0 == 0.f) EXPECT_EQ(d.dx0, Vec3f{});
    }
    EXPECT_GT(pulled, 100);
}

TEST(StrainLimit, DegenerateInputDoesNothing)
{
    const Vec3f p{1, 2, 3}, q{3, 2, 3};
    Correction2 d;
    EXPECT_FALSE(strainLimitCorrection(p, q, 0.f, 0.f, 1.f, 0.1f, &d)); // both pinned
    EXPECT_FALSE(strainLimitCorrection(p, p, 1.f, 1.f, 0.f, 0.1f, &d)); // coincident, rest 0
    EXPECT_FALSE(strainLimitCorrection(p, Vec3f{INFINITY, 0, 0}, 1.f, 1.f, 1.f, 0.1f, &d));
    EXPECT_FALSE(strainLimitCorrection(p, Vec3f{NAN, 0, 0}, 1.f, 1.f, 1.f, 0.1f, &d));
    // Exactly at the limit (2 = 1.0 * 2): nothing to do.
    EXPECT_FALSE(strainLimitCorrection(p, q, 1.f, 1.f, 1.f, 1.f, &d));
    ASSERT_TRUE(strainLimitCorrection(p, q, 1.f, 1.f, 1.f, 0.5f, &d));
    EXPECT_FLOAT_EQ(d.dx0.x, 0.25f);
    EXPECT_FLOAT_EQ(d.dx1.x, -0.25f);
}

TEST(Distance, DegenerateInputGivesZero)
{
    const Vec3f p{1, 2, 3};
    Correction2 d = distanceCorrection(p, p, 1.f, 1.f, 0.5f, 0.f, 0.01f);
    EXPECT_EQ(d.dx0, Vec3f{});
    EXPECT_EQ(d.dx1, Vec3f{});
    d = distanceCorrection(p, Vec3f{2, 2, 3}, 0.f, 0.f, 0.5f, 0.f, 0.01f);
    EXPECT_EQ(d.dx0, Vec3f{});
    EXPECT_EQ(d.dx1, Vec3f{});
    d = distanceCorrection(p, Vec3f{2, 2, 3}, 1.f, 1.f, 0.5f, 0.f, 0.f); // h = 0, rigid: fine
    EXPECT_FLOAT_EQ(d.dx0.x, 0.25f);
    d = distanceCorrection(p, Vec3f{2, 2, 3}, 1.f, 1.f, 0.5f, 1e-3f, 0.f); // h = 0, soft: no move
    EXPECT_TRUE(isFinite(d.dx0) && isFinite(d.dx1));
    EXPECT_EQ(d.dx0, Vec3f{});
}

// ---- dihedral ------------------------------------------------------------------------------

TEST(Dihedral, AngleOfConstructedHinges)
{
    for (double theta : {0.05, 0.5, 1.0, kPi / 2, 2.0, 3.0, kPi - 1e-3, kPi}) {
        EXPECT_NEAR(dihedralAngle(hingeAt(theta)), theta, 2e-6) << theta;
        EXPECT_NEAR(dihedralAngle(rigid(hingeAt(theta), 0.7, {3, -1, 2})), theta, 2e-5) << theta;
        // Unsigned: folding the other way gives the same angle.
        EXPECT_NEAR(dihedralAngle(hingeAt(-theta)), theta, 2e-6) << theta;
    }
    // Near flat the angle keeps its digits (acos(n1 . n2) would resolve only ~3e-4 rad here).
    EXPECT_NEAR(dihedralAngle(hingeAt(kPi - 1e-4)), kPi - 1e-4, 1e-6);
}

TEST(Dihedral, GradientMatchesFiniteDifferences)
{
    std::mt19937 rng(3);
    int tested = 0;
    for (int t = 0; t < 60; ++t) {
        Hinge x{randomVec(rng, 1), randomVec(rng, 1), randomVec(rng, 1), randomVec(rng, 1)};
        const double theta = dihedralAngle(x);
        // Stay away from the kinks at 0 and pi, where the unsigned angle has no gradient.
        if (theta < 0.2 || theta > kPi - 0.2) continue;
        const double c = 0.05;
        const Correction4 d = dihedralBendingCorrection(x, kUnit, float(theta - c), 0.f, 0.01f);
        const auto g = recoveredGradient(d, c);
        const auto fd = finiteDifference(x, [](const Hinge& p) { return double(dihedralAngle(p)); }, 1e-3f);
        float scale = 0;
        for (const Vec3f& v : fd) scale = std::max(scale, length(v));
        expectNear(g, fd, 3e-3f * scale + 1e-4f);
        ++tested;
    }
    EXPECT_GT(tested, 20);
}

TEST(Dihedral, GradientIsFiniteAndCorrectAtAlmostFlat)
{
    // Appendix A's acos form is 0/0 here; the closed form must still match the exact gradient:
    // for this hinge x2 moves along -y (its triangle's normal) at 1/0.7 rad per metre.
    const Hinge x = hingeAt(kPi - 1e-3);
    const double c = -1e-3;
    const Correction4 d = dihedralBendingCorrection(x, kUnit, float(kPi), 0.f, 0.01f);
    const auto g = recoveredGradient(d, c);
    for (const Vec3f& v : g) EXPECT_TRUE(isFinite(v));
    EXPECT_NEAR(std::fabs(g[2].y), 1 / 0.7, 1e-3);
    EXPECT_NEAR(std::fabs(g[3].y), 1 / 0.9, 1e-3);
}

TEST(Dihedral, ConservesMomentumAndReducesC)
{
    std::mt19937 rng(5);
    const std::array<float, 4> w{1.f, 0.5f, 2.f, 0.25f};
    for (int t = 0; t < 50; ++t) {
        const double theta = 0.3 + 2.5 * double(rng() % 1000) / 1000.0;
        // Draws sequenced (argument order is unspecified: GCC and clang would differ).
        const float len = 0.2f + float(rng() % 5) / 10.f;
        const double angle = double(rng() % 100) / 10.0;
        const Vec3f shift = randomVec(rng, 2);
        const Hinge x = rigid(hingeAt(theta, len), angle, shift);
        const double rest = theta + (double(rng() % 200) / 1000.0 - 0.1); // |C| <= 0.1 rad
        const Correction4 d = dihedralBendingCorrection(x, w, float(rest), 0.f, 0.01f);
        Hinge y = x;
        Vec3f p{}, l{};
        for (int i = 0; i < 4; ++i) {
            y[i] += d.dx[i];
            p += d.dx[i] / w[i];                   // linear momentum change
            l += cross(x[i], d.dx[i] / w[i]);       // angular momentum change (first order)
        }
        EXPECT_LT(length(p), 1e-5f);
        EXPECT_LT(length(l), 1e-4f);
        const double before = std::fabs(theta - rest), after = std::fabs(dihedralAngle(y) - rest);
        // One Newton step on a smooth C: quadratic convergence for small C.
        EXPECT_LT(after, 0.1 * before + 1e-5) << "theta " << theta << " rest " << rest;
    }
}

TEST(Dihedral, ComplianceScalesTheStep)
{
    const Hinge x = hingeAt(2.0);
    const float h = 0.01f;
    const Correction4 rigidStep = dihedralBendingCorrection(x, kUnit, 2.1f, 0.f, h);
    // S = sum w |grad C|^2 from the rigid step: |dx|^2 = C^2 / S.
    double n2 = 0;
    for (const Vec3f& v : rigidStep.dx) n2 += dlen(v) * dlen(v);
    const double s = 0.1 * 0.1 / n2;
    const float alpha = 1e-4f;
    const Correction4 soft = dihedralBendingCorrection(x, kUnit, 2.1f, alpha, h);
    const double ratio = s / (s + alpha / (double(h) * h));
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(soft.dx[i][k], rigidStep.dx[i][k] * ratio, 1e-6);
}

TEST(Dihedral, DegenerateHingesGiveZeroNotNaN)
{
    const std::array<Hinge, 5> bad{
        Hinge{Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, 0.5f}, Vec3f{1, 0, 0.5f}}, // x2 on the edge
        Hinge{Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{1, 0, 0.5f}, Vec3f{0, 0, 2}},    // x3 on the line
        Hinge{Vec3f{0, 0, 0}, Vec3f{0, 0, 0}, Vec3f{1, 0, 0.5f}, Vec3f{0, 1, 0.5f}}, // zero edge
        Hinge{Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, 2}, Vec3f{0, 0, 3}},       // all collinear
        Hinge{Vec3f{1, 1, 1}, Vec3f{1, 1, 1}, Vec3f{1, 1, 1}, Vec3f{1, 1, 1}},       // one point
    };
    for (const Hinge& x : bad) {
        EXPECT_FLOAT_EQ(dihedralAngle(x), float(kPi));
        for (float alpha : {0.f, 1e-3f}) EXPECT_TRUE(allZero(dihedralBendingCorrection(x, kUnit, 1.f, alpha, 0.01f)));
    }
    // All pinned: nothing moves.
    EXPECT_TRUE(allZero(dihedralBendingCorrection(hingeAt(1.0), {0, 0, 0, 0}, 2.f, 0.f, 0.01f)));
}

// ---- isometric -----------------------------------------------------------------------------

TEST(Isometric, FlatHingesHaveZeroCAndGradient)
{
    std::mt19937 rng(9);
    for (int t = 0; t < 50; ++t) {
        // A random asymmetric flat hinge (theta = pi), randomly placed and oriented.
        // Draws sequenced (argument order is unspecified: GCC and clang would differ).
        const float z2 = float(rng() % 100) / 50.f - 0.5f;
        const float z3 = float(rng() % 100) / 50.f - 0.5f;
        const float d2 = 0.2f + float(rng() % 100) / 100.f;
        const float d3 = 0.2f + float(rng() % 100) / 100.f;
        const double angle = double(rng() % 100) / 10.0;
        const Vec3f shift = randomVec(rng, 3);
        const Hinge rest = rigid(hingeAt(kPi, z2, z3, d2, d3), angle, shift);
        const auto q = isometricBendingQ(rest);
        double qmax = 0;
        for (float v : q) qmax = std::max(qmax, double(std::fabs(v)));
        ASSERT_GT(qmax, 0.0);
        EXPECT_NEAR(isometricC(rest, q), 0.0, 1e-5 * qmax);
        // Corrections vanish with the gradient (and never 0/0 to NaN).
        const Correction4 d = isometricBendingCorrection(rest, kUnit, q, 0.f, 0.01f);
        for (const Vec3f& v : d.dx) EXPECT_LT(length(v), 1e-5f);
        for (const Vec3f& v : d.dx) EXPECT_TRUE(isFinite(v));
        // The gradient itself, sum_j Q_ij x_j (computed relative to x0: Q kills translations).
        for (int i = 0; i < 4; ++i) {
            double g[3] = {0, 0, 0};
            for (int j = 0; j < 4; ++j)
                for (int k = 0; k < 3; ++k) g[k] += qEntry(q, i, j) * (double(rest[j][k]) - rest[0][k]);
            EXPECT_LT(std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), 1e-5 * qmax);
        }
        // Rows of Q sum to zero (translation invariance).
        for (int i = 0; i < 4; ++i)
            EXPECT_NEAR(qEntry(q, i, 0) + qEntry(q, i, 1) + qEntry(q, i, 2) + qEntry(q, i, 3), 0.0, 1e-5 * qmax);
    }
}

TEST(Isometric, FoldedHingeMatchesClosedForm)
{
    // Q depends only on edge lengths, so a hinge folded isometrically to theta has
    // C = 6 |e|^2 cos^2(theta/2) / (A0 + A1) (derivation in constraints.cpp). This pins the
    // cotangent weights to the (a, b, c, d) ordering: a wrong pairing is not zero when flat or
    // gives another value here.
    const float z2 = 0.3f, z3 = 0.8f, d2 = 0.7f, d3 = 0.4f;
    const double area = 0.5 * 1.0 * d2 + 0.5 * 1.0 * d3;
    for (double restTheta : {kPi, 2.0, 1.0}) {
        const auto q = isometricBendingQ(hingeAt(restTheta, z2, z3, d2, d3));
        for (double theta : {kPi, 2.5, 1.5, 0.5}) {
            const Hinge x = rigid(hingeAt(theta, z2, z3, d2, d3), 1.3, {0.5f, -2, 1});
            const double expected = 6.0 * std::pow(std::cos(theta / 2), 2) / area;
            // Tolerance: the float rounding of Q's entries, ~1e-6 |Q| |x|^2 (|Q| ~ 10 here).
            EXPECT_NEAR(isometricC(x, q), expected, 1e-4 * (1 + expected)) << restTheta << " " << theta;
            const Correction4 d = isometricBendingCorrection(x, kUnit, q, 0.f, 0.01f);
            if (theta == kPi)
                for (const Vec3f& v : d.dx) EXPECT_LT(length(v), 1e-5f); // flat: nothing to do
            else EXPECT_FALSE(allZero(d));
        }
    }
}

TEST(Isometric, GradientMatchesFiniteDifferencesAndStepReducesC)
{
    std::mt19937 rng(13);
    const std::array<float, 4> w{1.f, 0.5f, 2.f, 0.25f};
    for (int t = 0; t < 30; ++t) {
        const float z2 = float(rng() % 100) / 100.f; // draws sequenced, as above
        const float z3 = float(rng() % 100) / 100.f;
        const float d2 = 0.3f + float(rng() % 100) / 100.f;
        const float d3 = 0.3f + float(rng() % 100) / 100.f;
        const Hinge rest = hingeAt(kPi, z2, z3, d2, d3);
        const auto q = isometricBendingQ(rest);
        Hinge x = rest;
        for (Vec3f& p : x) p += randomVec(rng, 0.15f);
        const double c = isometricC(x, q);
        ASSERT_GT(c, 0.0); // Q is positive semi-definite
        const auto g = recoveredGradient(isometricBendingCorrection(x, kUnit, q, 0.f, 0.01f), c);
        const auto fd = finiteDifference(x, [&](const Hinge& p) { return isometricC(p, q); }, 1e-3f);
        float scale = 0;
        for (const Vec3f& v : fd) scale = std::max(scale, length(v));
        expectNear(g, fd, 1e-3f * scale);

        // Unequal masses: momentum conserved, and C (quadratic) drops to about a quarter.
        const Correction4 d = isometricBendingCorrection(x, w, q, 0.f, 0.01f);
        Hinge y = x;
        Vec3f p{};
        for (int i = 0; i < 4; ++i) {
            y[i] += d.dx[i];
            p += d.dx[i] / w[i];
        }
        EXPECT_LT(length(p), 1e-5f);
        EXPECT_NEAR(isometricC(y, q), 0.25 * c, 1e-4 * c + 1e-7);
        // Compliant: a smaller step in the same direction.
        const Correction4 soft = isometricBendingCorrection(x, w, q, 1e-3f, 0.01f);
        Hinge z = x;
        for (int i = 0; i < 4; ++i) z[i] += soft.dx[i];
        EXPECT_LT(isometricC(z, q), c);
        EXPECT_GT(isometricC(z, q), isometricC(y, q));
    }
}

TEST(Isometric, DegenerateRestGivesZeroQ)
{
    const Hinge bad{Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, 0.5f}, Vec3f{1, 0, 0.5f}};
    const auto q = isometricBendingQ(bad);
    for (float v : q) EXPECT_EQ(v, 0.f);
    EXPECT_TRUE(allZero(isometricBendingCorrection(hingeAt(1.0), kUnit, q, 0.f, 0.01f)));
    const Hinge point{Vec3f{1, 1, 1}, Vec3f{1, 1, 1}, Vec3f{1, 1, 1}, Vec3f{1, 1, 1}};
    for (float v : isometricBendingQ(point)) EXPECT_EQ(v, 0.f);
    // Valid Q on a collapsed current shape: C = 0, gradient 0, no 0/0.
    const auto good = isometricBendingQ(hingeAt(kPi));
    for (const Vec3f& v : isometricBendingCorrection(point, kUnit, good, 0.f, 0.01f).dx) EXPECT_EQ(v, Vec3f{});
}

TEST(Isometric, TheFactorReproducesQAndItsCorrectionIsQs)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.2f, 1.5f);
    for (int n = 0; n < 200; ++n) {
        const float z2 = u(rng) - 0.5f, z3 = u(rng), d2 = u(rng), d3 = u(rng);
        // Flat and folded rest hinges (Q depends on the rest edge lengths only).
        const Hinge rest = hingeAt(n % 2 ? kPi : 1.0 + 0.01 * n, z2, z3, d2, d3);
        const auto q = isometricBendingQ(rest);
        const auto k = isometricBendingFactor(q);
        // Q = k k^T, to the float rounding of Q's entries.
        double qmax = 0;
        for (float v : q) qmax = std::max(qmax, double(std::fabs(v)));
        for (int i = 0, m = 0; i < 4; ++i)
            for (int j = i; j < 4; ++j, ++m) EXPECT_NEAR(k[i] * k[j], q[m], 1e-6 * qmax) << i << j;
        Hinge x = rest;
        for (auto& p : x) p += randomVec(rng, 0.2f);
        const std::array<float, 4> w{u(rng), u(rng), 0.f, u(rng)};
        // The XPBD step of C = 1/2 sum_ij Q_ij x_i . x_j, grad_i C = sum_j Q_ij x_j, straight
        // from the 10 entries (in double, positions relative to x0 as the kernel takes them).
        double xd[4][3], g[4][3] = {}, c = 0.0;
        for (int i = 0; i < 4; ++i)
            for (int a = 0; a < 3; ++a) xd[i][a] = double(x[i][a]) - double(x[0][a]);
        const auto Q = [&](int i, int j) { return double(q[i <= j ? i * 4 - i * (i - 1) / 2 + (j - i) : j * 4 - j * (j - 1) / 2 + (i - j)]); };
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                for (int a = 0; a < 3; ++a) g[i][a] += Q(i, j) * xd[j][a], c += 0.5 * Q(i, j) * xd[i][a] * xd[j][a];
        for (float compliance : {0.f, 1e-4f}) {
            const float h = 0.005f;
            double denom = double(compliance) / (double(h) * h), gmax = 0.0;
            for (int i = 0; i < 4; ++i)
                for (int a = 0; a < 3; ++a) denom += double(w[i]) * g[i][a] * g[i][a], gmax = std::max(gmax, std::fabs(g[i][a]));
            const Correction4 b = isometricBendingCorrection(x, w, k, compliance, h);
            for (int i = 0; i < 4; ++i)
                for (int a = 0; a < 3; ++a) {
                    const double ref = -c / denom * double(w[i]) * g[i][a];
                    // Q's float entries against k's: their rounding, times the step's scale.
                    EXPECT_NEAR(b.dx[i][a], ref, 1e-4 * (std::fabs(c) / denom * gmax * 2.0) + 1e-9) << n << " vertex " << i;
                }
        }
    }
    const Hinge bad{Vec3f{0, 0, 0}, Vec3f{0, 0, 1}, Vec3f{0, 0, 0.5f}, Vec3f{1, 0, 0.5f}};
    for (float v : isometricBendingFactor(isometricBendingQ(bad))) EXPECT_EQ(v, 0.f);
}
