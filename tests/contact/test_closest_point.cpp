// The smallest phi on a triangle or an edge (PGD and Frank-Wolfe) against a dense brute-force
// search on exact analytic SDFs, the Euclidean projection onto a triangle, and bounding-sphere
// culling against every contact the brute force finds.
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/sdf/analytic.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

using namespace sdfcloth;

namespace {

// ---- random geometry (std::mt19937 is specified bit for bit; the distributions are not) ----
// Every draw is a named local: the order of a call's arguments and of an operator's operands is
// unspecified (GCC and clang differ), and it would give each compiler different triangles.
float uniform(std::mt19937& g, float lo, float hi)
{
    return lo + (hi - lo) * static_cast<float>(g() >> 8) * (1.f / 16777216.f);
}
Vec3f randomUnit(std::mt19937& g)
{
    for (;;) {
        const Vec3f v{uniform(g, -1, 1), uniform(g, -1, 1), uniform(g, -1, 1)};
        const float l = length(v);
        if (l > 0.1f && l <= 1.f) return v / l;
    }
}
/// Two unit vectors perpendicular to n and to each other.
void tangents(const Vec3f& n, Vec3f* t1, Vec3f* t2)
{
    const Vec3f a = std::fabs(n.x) < 0.9f ? Vec3f{1, 0, 0} : Vec3f{0, 1, 0};
    *t1 = normalizedOrZero(cross(n, a));
    *t2 = cross(n, *t1);
}

struct Triangle {
    Vec3f x[3];
    float longest() const
    {
        return std::max({length(x[1] - x[0]), length(x[2] - x[1]), length(x[0] - x[2])});
    }
    Vec3f centroid() const { return (x[0] + x[1] + x[2]) * (1.f / 3.f); }
};

enum class Shape { General, Obtuse, Sliver };

/// A triangle of size about `size` with its centroid at the origin, lying roughly in the plane
/// normal to n (tilted by up to `tilt` radians): general, obtuse (apex angle 100-170 degrees)
/// or a sliver (third corner 1e-3 of the length off the longest edge).
Triangle randomTriangle(std::mt19937& g, const Vec3f& n, float size, Shape shape, float tilt)
{
    Vec3f t1, t2;
    tangents(normalizedOrZero(n + randomUnit(g) * tilt), &t1, &t2);
    const float rot = uniform(g, 0.f, 6.2831853f);
    const Vec3f u = t1 * std::cos(rot) + t2 * std::sin(rot), v = cross(normalizedOrZero(cross(t1, t2)), u);
    Vec3f p[3];
    if (shape == Shape::General) {
        for (Vec3f& q : p) {
            const float a = uniform(g, -size, size), b = uniform(g, -size, size);
            q = u * a + v * b;
        }
    } else {
        const float half = size * uniform(g, 0.6f, 1.f);
        const float apex = uniform(g, 100.f, 170.f) * 3.14159265f / 180.f;
        const float h = shape == Shape::Obtuse ? half / std::tan(apex / 2) : 2e-3f * half;
        const float s = uniform(g, -0.5f, 0.5f) * half; // apex off the middle: scalene
        p[0] = u * -half;
        p[1] = u * half;
        p[2] = u * s + v * h;
    }
    Triangle t{{p[0], p[1], p[2]}};
    const Vec3f c = t.centroid();
    for (Vec3f& q : t.x) q -= c;
    return t;
}
Triangle translated(Triangle t, const Vec3f& d)
{
    for (Vec3f& q : t.x) q += d;
    return t;
}

// ---- brute force ------------------------------------------------------------------------
struct Brute {
    float phi = INFINITY;
    float w[3] = {1, 0, 0};
    Vec3f point{};
};

/// Dense barycentric grid (n x n), then a 10x finer grid over the two coarse cells around the
/// best sample, so that its own error is well below the tolerance tested.
Brute bruteTriangle(const Sdf& sdf, const Triangle& t, int n = 200)
{
    Brute b;
    auto visit = [&](double w1, double w2) {
        if (w1 < 0 || w2 < 0 || w1 + w2 > 1) return;
        const float w[3] = {static_cast<float>(1 - w1 - w2), static_cast<float>(w1), static_cast<float>(w2)};
        const Vec3f p = t.x[0] * w[0] + t.x[1] * w[1] + t.x[2] * w[2];
        const float phi = sdf.wsValue(p);
        if (phi < b.phi) b = Brute{phi, {w[0], w[1], w[2]}, p};
    };
    for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) visit(double(i) / n, double(j) / n);
    const double c1 = b.w[1], c2 = b.w[2], h = 1.0 / n;
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j) visit(c1 + i * h / 10, c2 + j * h / 10);
    return b;
}
Brute bruteEdge(const Sdf& sdf, const Vec3f& x0, const Vec3f& x1, int n = 4000)
{
    Brute b;
    auto visit = [&](double t) {
        if (t < 0 || t > 1) return;
        const float w1 = static_cast<float>(t);
        const Vec3f p = x0 * (1 - w1) + x1 * w1;
        const float phi = sdf.wsValue(p);
        if (phi < b.phi) b = Brute{phi, {1 - w1, w1, 0}, p};
    };
    for (int i = 0; i <= n; ++i) visit(double(i) / n);
    const double c = b.w[1];
    for (int i = -20; i <= 20; ++i) visit(c + i / (10.0 * n));
    return b;
}

ClosestPointSettings with(ContactOptimizer o)
{
    ClosestPointSettings s;
    s.optimizer = o;
    return s;
}

void expectValidWeights(const ClosestPoint& r, const Vec3f* x, int n)
{
    float sum = 0;
    for (int i = 0; i < 3; ++i) {
        EXPECT_GE(r.w[i], 0.f);
        sum += r.w[i];
    }
    EXPECT_NEAR(sum, 1.f, 1e-6f);
    if (n == 2) EXPECT_EQ(r.w[2], 0.f);
    Vec3f p = x[0] * r.w[0] + x[1] * r.w[1];
    if (n == 3) p += x[2] * r.w[2];
    EXPECT_LT(length(p - r.point), 1e-6f * (1 + length(p)));
}

/// Worst error seen and iterations used, per optimizer.
struct Stats {
    float worstPhi = 0, worstPos = 0;
    long iterations = 0, calls = 0;
    void add(const ClosestPoint& r) { iterations += r.iterations, ++calls; }
    double meanIterations() const { return calls ? double(iterations) / calls : 0; }
};

constexpr ContactOptimizer kOptimizers[] = {ContactOptimizer::ProjectedGradient, ContactOptimizer::FrankWolfe};

/// One triangle: the optimiser's phi agrees with the brute force within tol * L, never rises
/// above the best start, and matches sdf(point).
void checkTriangle(const Sdf& sdf, const Triangle& t, ContactOptimizer o, Stats* st, const Brute& b,
                   const Vec3f* uniqueMinimum = nullptr, float posTol = 0, float phiTol = 1e-3f)
{
    const float L = t.longest();
    const ClosestPoint r = closestPointOnTriangle(sdf, t.x[0], t.x[1], t.x[2], with(o));
    st->add(r);
    expectValidWeights(r, t.x, 3);
    EXPECT_EQ(r.phi, sdf.wsValue(r.point));
    const float err = std::fabs(r.phi - b.phi) / L;
    st->worstPhi = std::max(st->worstPhi, err);
    EXPECT_LT(err, phiTol) << toString(o) << " phi " << r.phi << " brute " << b.phi << " L " << L << " on "
                          << sdf.describe();
    if (uniqueMinimum) {
        const float pe = length(r.point - *uniqueMinimum) / L;
        st->worstPos = std::max(st->worstPos, pe);
        EXPECT_LT(pe, posTol) << toString(o) << " on " << sdf.describe();
    }
}

void report(const char* what, const Stats* st)
{
    for (int k = 0; k < 2; ++k)
        std::printf("[ stats    ] %s %-11s worst |phi - brute| / L = %.2e, worst |x - x*| / L = %.2e, "
                    "mean iterations %.2f\n",
                    what, toString(kOptimizers[k]), st[k].worstPhi, st[k].worstPos, st[k].meanIterations());
}

// ---- minimum over a triangle ------------------------------------------------------------

TEST(ClosestPointTriangle, TiltedPlaneMatchesBruteForce)
{
    std::mt19937 g(11);
    const PlaneSdf plane(Vec3f{0.3f, 1.f, -0.2f}, 0.05f);
    Stats st[2];
    for (int k = 0; k < 60; ++k) {
        const Shape shape = static_cast<Shape>(k % 3);
        const float size = uniform(g, 0.02f, 0.3f);
        const Vec3f n = randomUnit(g);
        const Triangle t0 = randomTriangle(g, n, size, shape, 0.5f);
        const Triangle t = translated(t0, Vec3f{uniform(g, -1, 1), uniform(g, -0.2f, 0.3f), uniform(g, -1, 1)});
        const Brute b = bruteTriangle(plane, t);
        for (int o = 0; o < 2; ++o) checkTriangle(plane, t, kOptimizers[o], &st[o], b);
    }
    report("plane ", st);
}

/// Triangles roughly tangent to a sphere, above it or cutting into it, so that the minimum is
/// usually inside the face; the minimiser is unique (the point nearest the centre).
TEST(ClosestPointTriangle, SphereMatchesBruteForce)
{
    std::mt19937 g(12);
    const Vec3f c{0.1f, -0.2f, 0.3f};
    const float R = 0.5f;
    const SphereSdf sphere(c, R);
    Stats st[2];
    int interior = 0;
    for (int k = 0; k < 90; ++k) {
        const Shape shape = static_cast<Shape>(k % 3);
        const Vec3f u = randomUnit(g);
        const float size = uniform(g, 0.02f, 0.25f);
        // Tilted by at most 0.2 size / R, shifted by 0.2 size: the centre's foot is near the face.
        const Triangle t0 = randomTriangle(g, u, size, shape, 0.2f * size / R);
        const float up = uniform(g, -0.3f, 0.5f);
        const Vec3f side = randomUnit(g);
        const Triangle t = translated(t0, c + u * (R + up * size) + side * (0.2f * size));
        const Brute b = bruteTriangle(sphere, t);
        float wc[3];
        projectOntoTriangle(c, t.x[0], t.x[1], t.x[2], wc);
        const Vec3f xStar = t.x[0] * wc[0] + t.x[1] * wc[1] + t.x[2] * wc[2];
        if (wc[0] > 0 && wc[1] > 0 && wc[2] > 0) ++interior;
        for (int o = 0; o < 2; ++o)
            checkTriangle(sphere, t, kOptimizers[o], &st[o], b, &xStar, o == 0 ? 1e-2f : 5e-2f);
    }
    EXPECT_GT(interior, 30); // the case the optimiser has to search for, not a corner
    report("sphere", st);
}

/// A box corner near the face (outside: phi is the distance to the corner point) or poking
/// through it (inside: the deepest point, where three face distances meet at a kink).
TEST(ClosestPointTriangle, BoxCornerMatchesBruteForce)
{
    std::mt19937 g(13);
    const Vec3f half{0.3f, 0.2f, 0.25f};
    const BoxSdf box(Vec3f{}, half);
    Stats st[2], inside[2];
    for (int k = 0; k < 90; ++k) {
        const Shape shape = static_cast<Shape>(k % 3);
        const Vec3f n = normalizedOrZero(Vec3f{1, 1, 1});
        const float size = uniform(g, 0.05f, 0.25f);
        const Triangle t0 = randomTriangle(g, n, size, shape, 0.4f);
        const float up = uniform(g, -0.15f, 0.3f);
        const Vec3f side = randomUnit(g);
        const Triangle t = translated(t0, half + n * (up * size) + side * (0.2f * size));
        const Brute b = bruteTriangle(box, t);
        // Inside the box phi is the largest of three face distances: kinks on the medial planes,
        // and the minimum over a triangle can sit where all three meet. PGD's two-gradient
        // bundle slides along one kink but not into a point where three meet; it stops up to
        // 9.3e-3 L short there (measured, this seed; 1e-3 L outside). Known limit: a cutting-
        // plane step on the three linearisations would reach it. The bound catches a broken PGD.
        checkTriangle(box, t, ContactOptimizer::ProjectedGradient, b.phi > 0 ? &st[0] : &inside[0], b, nullptr, 0,
                      b.phi > 0 ? 1e-3f : 2e-2f);
        // Frank-Wolfe only moves towards corners. Where the minimum lies on an edge or inside
        // the face in a sharp valley (outside, near the box's corner), it zig-zags between
        // corners (the known O(1/k) rate); inside, its linearisation jumps on the kinks above.
        // 20 iterations get within a few 1e-2 L there (measured 3.4e-2): this bound catches a
        // broken Frank-Wolfe, not its slowness.
        checkTriangle(box, t, ContactOptimizer::FrankWolfe, b.phi > 0 ? &st[1] : &inside[1], b, nullptr, 0, 5e-2f);
    }
    report("box   ", st); // the triangles whose minimum lies outside the box
    for (int k = 0; k < 2; ++k)
        std::printf("[ stats    ] box    %-11s inside the box: worst |phi - brute| / L = %.2e, mean iterations %.2f\n",
                    toString(kOptimizers[k]), inside[k].worstPhi, inside[k].meanIterations());
}

// ---- minimum over an edge ---------------------------------------------------------------

TEST(ClosestPointEdge, MatchesBruteForceOnPlaneSphereBox)
{
    std::mt19937 g(14);
    const PlaneSdf plane(Vec3f{0.3f, 1.f, -0.2f}, 0.05f);
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    const BoxSdf box(Vec3f{}, Vec3f{0.3f, 0.2f, 0.25f});
    const Sdf* sdfs[] = {&plane, &sphere, &box};
    Stats st[2];
    for (int k = 0; k < 300; ++k) {
        const Sdf& sdf = *sdfs[k % 3];
        const float size = uniform(g, 0.02f, 0.3f);
        const Vec3f u = randomUnit(g);
        const Vec3f anchor = k % 3 == 0 ? Vec3f{uniform(g, -1, 1), 0.05f, uniform(g, -1, 1)}
                             : k % 3 == 1 ? u * 0.5f
                                          : Vec3f{0.3f, 0.2f, 0.25f};
        Vec3f t1, t2;
        tangents(u, &t1, &t2);
        const Vec3f d = normalizedOrZero(t1 + randomUnit(g) * 0.4f) * size;
        const float up = uniform(g, -0.2f, 0.3f);
        const Vec3f side = randomUnit(g);
        const Vec3f mid = anchor + u * (up * size) + side * (0.2f * size);
        const Vec3f x[2] = {mid - d * uniform(g, 0.2f, 1.f), mid + d * uniform(g, 0.2f, 1.f)};
        const float L = length(x[1] - x[0]);
        const Brute b = bruteEdge(sdf, x[0], x[1]);
        for (int o = 0; o < 2; ++o) {
            const ClosestPoint r = closestPointOnEdge(sdf, x[0], x[1], with(kOptimizers[o]));
            st[o].add(r);
            expectValidWeights(r, x, 2);
            const float err = std::fabs(r.phi - b.phi) / L;
            st[o].worstPhi = std::max(st[o].worstPhi, err);
            EXPECT_LT(err, 1e-3f) << toString(kOptimizers[o]) << " on " << sdf.describe() << " phi " << r.phi
                                  << " brute " << b.phi << " w " << r.w[1] << " vs " << b.w[1] << " its " << r.iterations
                                  << " x0 " << x[0].x << "," << x[0].y << "," << x[0].z << " x1 " << x[1].x << ","
                                  << x[1].y << "," << x[1].z;
        }
    }
    report("edges ", st);
}

/// Collinear corners and a single point: searched as the longest edge, never NaN.
TEST(ClosestPointTriangle, DegenerateTriangleIsSearchedAsItsLongestEdge)
{
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    const Vec3f a{-0.2f, 0.55f, 0.1f}, b{0.3f, 0.55f, 0.1f}, m{0.05f, 0.55f, 0.1f};
    for (ContactOptimizer o : kOptimizers) {
        // The longest edge is (a, b), m lies between them: the minimum is above the centre.
        const ClosestPoint r = closestPointOnTriangle(sphere, m, a, b, with(o));
        const Vec3f x[3] = {m, a, b};
        expectValidWeights(r, x, 3);
        EXPECT_EQ(r.w[0], 0.f);
        EXPECT_NEAR(r.point.x, 0.f, 1e-3f);
        EXPECT_NEAR(r.phi, std::sqrt(0.55f * 0.55f + 0.01f) - 0.5f, 1e-5f);
        const ClosestPoint e = closestPointOnEdge(sphere, a, b, with(o));
        EXPECT_EQ(r.phi, e.phi);

        const ClosestPoint p = closestPointOnTriangle(sphere, a, a, a, with(o));
        EXPECT_EQ(p.point, a);
        EXPECT_EQ(p.iterations, 0);
        EXPECT_FALSE(std::isnan(p.w[0] + p.w[1] + p.w[2]));
    }
}

/// A field with no direction (a saturated grid's far field): the search stops at its start.
class FlatSdf final : public Sdf {
public:
    float wsValueAndGradient(const Vec3f&, Vec3f* grad) const override
    {
        *grad = Vec3f{};
        return 0.3f;
    }
    BBox3f wsBounds() const override { return {}; }
    std::string describe() const override { return "flat"; }
};

TEST(ClosestPointTriangle, ZeroGradientReturnsTheStart)
{
    const FlatSdf flat;
    for (ContactOptimizer o : kOptimizers) {
        const ClosestPoint r = closestPointOnTriangle(flat, Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, Vec3f{0, 1, 0}, with(o));
        EXPECT_EQ(r.iterations, 0);
        EXPECT_FLOAT_EQ(r.w[0], 1.f / 3); // the centroid wins ties with the corners
        EXPECT_EQ(r.phi, 0.3f);
        const ClosestPoint e = closestPointOnEdge(flat, Vec3f{0, 0, 0}, Vec3f{1, 0, 0}, with(o));
        EXPECT_EQ(e.iterations, 0);
        EXPECT_EQ(e.w[0], 0.5f);
    }
}

/// A thin rod seen through a narrow band: the capsule's distance clamped at `band`, with a
/// zero gradient where clamped (what a VdbSdf returns beyond its band).
class NarrowBandRod final : public Sdf {
public:
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override
    {
        const float d = rod.wsValueAndGradient(p, grad);
        if (d < band) return d;
        *grad = Vec3f{};
        return band;
    }
    BBox3f wsBounds() const override { return rod.wsBounds(); }
    std::string describe() const override { return "narrow-band rod"; }

    CapsuleSdf rod{Vec3f{-2.f, 0.f, 0.06f}, Vec3f{2.f, 0.f, 0.06f}, 0.01f};
    float band = 0.0075f;
};

TEST(ClosestPointTriangle, AThinSolidBetweenSaturatedCornersIsStillFound)
{
    // The rod (1 cm radius, band 7.5 mm) crosses the triangle's interior (20 cm edges); the
    // corners and the centroid are all beyond the band, where the field is flat. The lattice
    // restart (2.5 cm spacing here) must find the rod.
    const NarrowBandRod rod;
    for (ContactOptimizer o : kOptimizers) {
        const ClosestPoint r = closestPointOnTriangle(rod, Vec3f{-0.1f, 0.f, 0.f}, Vec3f{0.1f, 0.f, 0.f},
                                                      Vec3f{0.f, 0.f, 0.2f}, with(o));
        EXPECT_LT(r.phi, -0.009f) << toString(o);
        EXPECT_NEAR(r.point.z, 0.06f, 0.002f) << toString(o);
        const ClosestPoint e = closestPointOnEdge(rod, Vec3f{0.02f, 0.f, -0.1f}, Vec3f{0.02f, 0.f, 0.1f}, with(o));
        EXPECT_LT(e.phi, -0.009f) << toString(o);
    }
}

// ---- iterations, start, determinism -------------------------------------------------------

TEST(ClosestPointTriangle, IterationLimitAndBestStart)
{
    std::mt19937 g(15);
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    for (int k = 0; k < 40; ++k) {
        const Vec3f u = randomUnit(g);
        const Triangle t = translated(randomTriangle(g, u, 0.2f, static_cast<Shape>(k % 3), 0.3f), u * 0.52f);
        // The best start by hand: centroid (as sum w_i x_i), then the corners.
        const float third = 1.f / 3.f;
        float start = sphere.wsValue(t.x[0] * third + t.x[1] * third + t.x[2] * third);
        for (const Vec3f& x : t.x) start = std::min(start, sphere.wsValue(x));
        for (ContactOptimizer o : kOptimizers) {
            ClosestPointSettings s = with(o);
            s.tolerance = 0;
            float previous = INFINITY;
            for (int it : {0, 1, 2, 3, 5, 10, 20, 50}) {
                s.iterations = it;
                const ClosestPoint r = closestPointOnTriangle(sphere, t.x[0], t.x[1], t.x[2], s);
                EXPECT_LE(r.iterations, it);
                EXPECT_GE(r.iterations, 0);
                if (it == 0) EXPECT_EQ(r.phi, start);
                EXPECT_LE(r.phi, start);
                EXPECT_LE(r.phi, previous) << "phi rose with more iterations";
                previous = r.phi;
            }
        }
    }
}

bool sameBits(const ClosestPoint& a, const ClosestPoint& b)
{
    return std::memcmp(a.w, b.w, sizeof a.w) == 0 && std::memcmp(&a.point, &b.point, sizeof a.point) == 0 &&
           std::memcmp(&a.phi, &b.phi, sizeof a.phi) == 0 &&
           std::memcmp(&a.gradient, &b.gradient, sizeof a.gradient) == 0 && a.iterations == b.iterations;
}

TEST(ClosestPointTriangle, Deterministic)
{
    std::mt19937 g(16);
    const BoxSdf box(Vec3f{}, Vec3f{0.3f, 0.2f, 0.25f}, 0.05f);
    for (int k = 0; k < 50; ++k) {
        const Vec3f n = randomUnit(g);
        const Triangle t = translated(randomTriangle(g, n, 0.2f, static_cast<Shape>(k % 3), 0.5f), n * 0.3f);
        for (ContactOptimizer o : kOptimizers) {
            const ClosestPoint a = closestPointOnTriangle(box, t.x[0], t.x[1], t.x[2], with(o));
            closestPointOnEdge(box, t.x[1], t.x[2], with(o)); // no state carries over between calls
            const ClosestPoint b = closestPointOnTriangle(box, t.x[0], t.x[1], t.x[2], with(o));
            EXPECT_TRUE(sameBits(a, b));
            const ClosestPoint c = closestPointOnEdge(box, t.x[0], t.x[1], with(o));
            const ClosestPoint d = closestPointOnEdge(box, t.x[0], t.x[1], with(o));
            EXPECT_TRUE(sameBits(c, d));
        }
    }
}

TEST(ClosestPoint, OptimizerNames)
{
    EXPECT_STREQ(toString(ContactOptimizer::ProjectedGradient), "pgd");
    EXPECT_STREQ(toString(ContactOptimizer::FrankWolfe), "frank-wolfe");
}

// ---- projection onto a triangle ------------------------------------------------------------

TEST(ProjectOntoTriangle, MatchesBruteForceNearestPoint)
{
    std::mt19937 g(17);
    float worst = 0;
    for (int k = 0; k < 150; ++k) {
        const Triangle t = randomTriangle(g, randomUnit(g), 1.f, static_cast<Shape>(k % 3), 0.f);
        const float L = t.longest();
        const Vec3f dir = randomUnit(g);
        const Vec3f p = dir * uniform(g, 0.f, 1.5f);
        float w[3];
        projectOntoTriangle(p, t.x[0], t.x[1], t.x[2], w);
        EXPECT_GE(w[0], 0.f);
        EXPECT_GE(w[1], 0.f);
        EXPECT_GE(w[2], 0.f);
        EXPECT_NEAR(w[0] + w[1] + w[2], 1.f, 1e-6f);
        const Vec3f q = t.x[0] * w[0] + t.x[1] * w[1] + t.x[2] * w[2];
        // The distance to p is an SDF of a point: the brute force finds its nearest sample.
        const SphereSdf point(p, 1e-6f);
        const Brute b = bruteTriangle(point, t);
        EXPECT_LE(length(q - p), length(b.point - p) + 1e-6f) << "not the nearest point";
        // Nearest point of a convex set is unique: |q - b|^2 <= |b - p|^2 - |q - p|^2.
        const float pe = length(q - b.point) / L;
        worst = std::max(worst, pe);
        EXPECT_LT(pe, 5e-3f);
    }
    std::printf("[ stats    ] projection worst |q - brute| / L = %.2e\n", worst);
}

TEST(ProjectOntoTriangle, CornerEdgeAndFaceRegions)
{
    const Vec3f a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
    float w[3];
    projectOntoTriangle(Vec3f{-1, -1, 2}, a, b, c, w);
    EXPECT_EQ(w[0], 1.f);
    projectOntoTriangle(Vec3f{0.5f, -2, 1}, a, b, c, w);
    EXPECT_FLOAT_EQ(w[1], 0.5f);
    EXPECT_EQ(w[2], 0.f);
    projectOntoTriangle(Vec3f{1, 1, 0}, a, b, c, w); // beyond the hypotenuse
    EXPECT_EQ(w[0], 0.f);
    EXPECT_FLOAT_EQ(w[1], 0.5f);
    projectOntoTriangle(Vec3f{0.25f, 0.25f, -3}, a, b, c, w);
    EXPECT_FLOAT_EQ(w[0], 0.5f);
    EXPECT_FLOAT_EQ(w[1], 0.25f);
    EXPECT_FLOAT_EQ(w[2], 0.25f);
    // Collinear and coincident corners: the nearest point of the segment, never NaN.
    projectOntoTriangle(Vec3f{1.5f, 1, 0}, a, Vec3f{2, 0, 0}, b, w);
    EXPECT_NEAR(w[0] * 0 + w[1] * 2 + w[2] * 1, 1.5f, 1e-6f);
    projectOntoTriangle(Vec3f{1, 1, 1}, a, a, a, w);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1.f, 1e-6f);
}

// ---- bounding sphere and culling ------------------------------------------------------------

TEST(BoundingSphere, ContainsTheCorners)
{
    std::mt19937 g(18);
    for (int k = 0; k < 2000; ++k) {
        const Vec3f n = randomUnit(g);
        const float size = uniform(g, 1e-3f, 10.f);
        const Triangle t0 = randomTriangle(g, n, size, static_cast<Shape>(k % 3), 0.f);
        const Vec3f dir = randomUnit(g);
        const Triangle t = translated(t0, dir * uniform(g, 0.f, 100.f));
        const BoundingSphere s = boundingSphere(t.x[0], t.x[1], t.x[2]);
        for (const Vec3f& x : t.x) EXPECT_LE(length(x - s.center), s.radius);
        const BoundingSphere e = boundingSphere(t.x[0], t.x[1]);
        EXPECT_LE(length(t.x[0] - e.center), e.radius);
        EXPECT_LE(length(t.x[1] - e.center), e.radius);
    }
}

/// Why the radius is the largest centroid-to-corner distance: a sphere with the circumradius
/// at the centroid leaves out a corner of this (100 degree apex) triangle.
TEST(BoundingSphere, CircumradiusAtTheCentroidDoesNotContainAnObtuseTriangle)
{
    const float apex = 100.f * 3.14159265f / 180.f;
    const Vec3f a{-std::sin(apex / 2), 0, 0}, b{std::sin(apex / 2), 0, 0}, c{0, std::cos(apex / 2), 0};
    const float ab = length(b - a), bc = length(c - b), ca = length(a - c);
    const float area = 0.5f * length(cross(b - a, c - a));
    const float circumradius = ab * bc * ca / (4 * area);
    const Vec3f centroid = (a + b + c) * (1.f / 3.f);
    const float far = std::max({length(a - centroid), length(b - centroid), length(c - centroid)});
    EXPECT_GT(far, circumradius * 1.01f);
    const BoundingSphere s = boundingSphere(a, b, c);
    EXPECT_GE(s.radius, far);
}

/// Culling must never drop a contact: whenever some point of the triangle is closer than the
/// thickness (the brute force finds one), canCull is false. Triangles are placed so that
/// phi(centre) straddles the culling threshold radius + thickness; obtuse ones with their far
/// corner pointing at the solid are the case a too-small sphere gets wrong, and that case is
/// exercised: culling with the circumradius at the centroid would drop some of these contacts.
TEST(BoundingSphere, CullingNeverDropsAContact)
{
    std::mt19937 g(19);
    const float thickness = 0.01f;
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    const BoxSdf box(Vec3f{}, Vec3f{0.3f, 0.2f, 0.25f});
    const PlaneSdf plane(Vec3f{0.2f, 1.f, 0.1f}, 0.f);
    const Sdf* sdfs[] = {&sphere, &box, &plane};
    int contacts = 0, nearThreshold = 0, droppedByCircumradius = 0;
    for (int k = 0; k < 3000; ++k) {
        const Sdf& sdf = *sdfs[k % 3];
        const Vec3f u = randomUnit(g);
        const Vec3f n = randomUnit(g);
        const float size = uniform(g, 0.01f, 0.2f);
        Triangle t = randomTriangle(g, n, size, k % 2 ? Shape::Obtuse : Shape::General, 0.f);
        const BoundingSphere s0 = boundingSphere(t.x[0], t.x[1], t.x[2]);
        const float target = uniform(g, 0.f, 1.2f) * (s0.radius + thickness);
        // A point at phi = target: along a ray from the solid's inside (phi is monotone there).
        Vec3f at;
        if (&sdf == &plane) {
            at = Vec3f{uniform(g, -1, 1), 0, uniform(g, -1, 1)};
            at.y = -(0.2f * at.x + 0.1f * at.z);
            at += normalizedOrZero(Vec3f{0.2f, 1.f, 0.1f}) * target;
        } else {
            float lo = 0, hi = 2;
            for (int i = 0; i < 40; ++i) {
                const float mid = 0.5f * (lo + hi);
                (sdf.wsValue(u * mid) < target ? lo : hi) = mid;
            }
            at = u * lo;
        }
        t = translated(t, at);
        const BoundingSphere s = boundingSphere(t.x[0], t.x[1], t.x[2]);
        const float phiCenter = sdf.wsValue(s.center);
        const Brute b = bruteTriangle(sdf, t, 24);
        if (b.phi >= thickness) continue;
        ++contacts;
        if (phiCenter > 0.8f * (s.radius + thickness)) ++nearThreshold;
        EXPECT_FALSE(canCull(phiCenter, s, thickness)) << "dropped a contact at phi " << b.phi;
        const float ab = length(t.x[1] - t.x[0]), bc = length(t.x[2] - t.x[1]), ca = length(t.x[0] - t.x[2]);
        const float circumradius = ab * bc * ca / (2 * length(cross(t.x[1] - t.x[0], t.x[2] - t.x[0])));
        if (canCull(phiCenter, BoundingSphere{s.center, circumradius}, thickness)) ++droppedByCircumradius;
    }
    EXPECT_GT(contacts, 300);
    EXPECT_GT(nearThreshold, 20);
    EXPECT_GT(droppedByCircumradius, 0);
    std::printf("[ stats    ] culling: %d contacts, %d near the threshold, %d a circumradius sphere would drop\n",
                contacts, nearThreshold, droppedByCircumradius);
}

/// Counts the queries: the search runs per element per substep, so its cost is its number of
/// SDF queries (deterministic, unlike a timing).
class CountingSdf final : public Sdf {
public:
    explicit CountingSdf(const Sdf& inner) : mInner(inner) {}
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override
    {
        ++count;
        return mInner.wsValueAndGradient(p, grad);
    }
    BBox3f wsBounds() const override { return mInner.wsBounds(); }
    std::string describe() const override { return mInner.describe(); }
    mutable long count = 0;

private:
    const Sdf& mInner;
};

TEST(ClosestPoint, QueriesAndTimePerCall)
{
    std::mt19937 g(20);
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    constexpr int n = 256;
    Triangle tris[n];
    for (Triangle& t : tris) {
        const Vec3f u = randomUnit(g);
        t = translated(randomTriangle(g, u, 0.05f, Shape::General, 0.3f), u * 0.51f);
    }
    for (ContactOptimizer o : kOptimizers) {
        const ClosestPointSettings s = with(o);
        const CountingSdf counting(sphere);
        long iterations = 0, worst = 0;
        for (const Triangle& t : tris) {
            const long before = counting.count;
            iterations += closestPointOnTriangle(counting, t.x[0], t.x[1], t.x[2], s).iterations;
            worst = std::max(worst, counting.count - before);
        }
        const double mean = double(counting.count) / n;
        // 4 for the start, then about 2 per iteration (one trial, one extension or halving).
        EXPECT_LT(mean, 4 + 3.0 * s.iterations) << toString(o);
        EXPECT_LE(worst, 4 + 2 * 40 * s.iterations) << toString(o); // bounded halvings
        float sink = 0;
        const auto t0 = std::chrono::steady_clock::now();
        for (int rep = 0; rep < 40; ++rep)
            for (const Triangle& t : tris) sink += closestPointOnTriangle(sphere, t.x[0], t.x[1], t.x[2], s).phi;
        const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / (40 * n);
        std::printf("[ stats    ] %-11s %d iterations: %.1f iterations, %.1f queries (worst %ld), %.0f ns per triangle "
                    "(sphere; sink %g)\n",
                    toString(o), s.iterations, double(iterations) / n, mean, worst, ns, sink);
    }
}

// ---- warm starts -----------------------------------------------------------------------------

/// A cone whose tip pokes 1 cm up through a horizontal triangle (edges ~0.2 m) at barycentric
/// (0.6, 0.3, 0.1), far from its corners and centroid: a few iterations from those stop short.
struct TipUnderTriangle {
    Vec3f x[3] = {{-0.1f, 0.f, -0.06f}, {0.12f, 0.f, -0.05f}, {0.f, 0.f, 0.13f}};
    Vec3f tip = x[0] * 0.6f + x[1] * 0.3f + x[2] * 0.1f;
    ConeSdf cone{tip - Vec3f{0.f, 0.3f, 0.f}, tip + Vec3f{0.f, 0.01f, 0.f}, 0.1f};
};

TEST(ClosestPointTriangle, WarmStartsAddUpOneIterationAtATime)
{
    // A contact's search goes on from where the last detection's ended: k searches of one
    // iteration each get as far as one search of about k iterations.
    const TipUnderTriangle t;
    const float exact = t.cone.wsValue(t.tip); // the lowest phi on the triangle: at the tip
    for (ContactOptimizer o : kOptimizers) {
        ClosestPointSettings s = with(o);
        s.iterations = 40;
        const ClosestPoint converged = closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s);
        EXPECT_NEAR(converged.phi, exact, 1e-4f) << toString(o);
        s.iterations = 1;
        const ClosestPoint cold = closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s);
        EXPECT_GT(cold.phi, exact + 0.01f) << toString(o) << ": one cold iteration should stop short of the tip";
        ClosestPoint warm = cold;
        float previous = cold.phi;
        for (int k = 0; k < 40; ++k) {
            warm = closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s, warm.w);
            EXPECT_LE(warm.phi, previous) << toString(o) << " search " << k; // never worse than where it was
            previous = warm.phi;
        }
        EXPECT_NEAR(warm.phi, converged.phi, 1e-4f) << toString(o);
        EXPECT_NEAR(length(warm.point - t.tip), 0.f, 2e-3f) << toString(o);
        // Started at the minimum, zero iterations return it: the warm start wins over the
        // corners and the centroid.
        s.iterations = 0;
        const ClosestPoint at = closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s, converged.w);
        EXPECT_EQ(at.phi, t.cone.wsValue(converged.point)) << toString(o);
    }
    // On an edge too: the segment through the tip's shadow.
    const Vec3f a = t.tip + Vec3f{-0.15f, 0.f, 0.02f}, b = t.tip + Vec3f{0.05f, 0.f, -0.00667f};
    ClosestPointSettings s = with(ContactOptimizer::ProjectedGradient);
    s.iterations = 0;
    const ClosestPoint cold = closestPointOnEdge(t.cone, a, b, s);
    const float w[2] = {0.25f, 0.75f}; // the tip's shadow on the segment
    const ClosestPoint warm = closestPointOnEdge(t.cone, a, b, s, w);
    EXPECT_LT(warm.phi, cold.phi);
    EXPECT_EQ(warm.w[0], 0.25f);
    EXPECT_EQ(warm.w[2], 0.f);
}

TEST(ClosestPointTriangle, WarmStartsThatAreNotBarycentricAreIgnored)
{
    const TipUnderTriangle t;
    for (ContactOptimizer o : kOptimizers) {
        ClosestPointSettings s = with(o);
        s.iterations = 3;
        const ClosestPoint cold = closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s);
        const float nan = std::nanf("");
        const float bad[][3] = {{nan, 0.5f, 0.5f}, {-0.5f, 1.f, 0.5f}, {1.f, 1.f, 0.f}, {0.1f, 0.1f, 0.1f},
                                {INFINITY, 0.f, 0.f}};
        for (const auto& w : bad) {
            EXPECT_TRUE(sameBits(closestPointOnTriangle(t.cone, t.x[0], t.x[1], t.x[2], s, w), cold)) << w[0];
            EXPECT_TRUE(sameBits(closestPointOnEdge(t.cone, t.x[0], t.x[1], s, w), closestPointOnEdge(t.cone, t.x[0], t.x[1], s)));
        }
        // A degenerate triangle is searched as its longest edge, without the warm start.
        const float w[3] = {0.2f, 0.3f, 0.5f};
        const Vec3f mid = (t.x[0] + t.x[1]) * 0.5f;
        EXPECT_TRUE(sameBits(closestPointOnTriangle(t.cone, t.x[0], t.x[1], mid, s, w),
                             closestPointOnTriangle(t.cone, t.x[0], t.x[1], mid, s)));
    }
}

} // namespace

TEST(ClosestPoint, ReaderOverloadsGiveTheSdfOverloadsBits)
{
    // The detector searches through one SdfReader per block of elements (a grid's keeps its
    // leaf between queries): the reader overloads (their own instantiation of the search) must
    // answer what the Sdf overloads do, warm start or not.
    struct CountingReader final : SdfReader {
        explicit CountingReader(const Sdf& s) : sdf(s) {}
        float wsValue(const Vec3f& p) override { return ++count, sdf.wsValue(p); }
        float wsValueAndGradient(const Vec3f& p, Vec3f* g) override { return ++count, sdf.wsValueAndGradient(p, g); }
        const Sdf& sdf;
        long count = 0;
    };
    std::mt19937 g(21);
    const SphereSdf sphere(Vec3f{0, 0, 0}, 0.5f);
    CountingReader reader(sphere);
    for (ContactOptimizer o : kOptimizers) {
        const ClosestPointSettings s = with(o);
        for (int n = 0; n < 64; ++n) {
            const Vec3f u = randomUnit(g);
            const Triangle t = translated(randomTriangle(g, u, 0.05f, Shape::General, 0.3f), u * 0.51f);
            const float warm[3] = {0.2f, 0.3f, 0.5f};
            const ClosestPoint viaReader = closestPointOnTriangle(reader, t.x[0], t.x[1], t.x[2], s, warm);
            const ClosestPoint edgeViaReader = closestPointOnEdge(reader, t.x[0], t.x[1], s);
            const ClosestPoint direct = closestPointOnTriangle(sphere, t.x[0], t.x[1], t.x[2], s, warm);
            const ClosestPoint edgeDirect = closestPointOnEdge(sphere, t.x[0], t.x[1], s);
            for (int k = 0; k < 3; ++k) ASSERT_EQ(viaReader.w[k], direct.w[k]);
            ASSERT_EQ(viaReader.phi, direct.phi);
            ASSERT_EQ(viaReader.gradient, direct.gradient);
            ASSERT_EQ(viaReader.iterations, direct.iterations);
            for (int k = 0; k < 3; ++k) ASSERT_EQ(edgeViaReader.w[k], edgeDirect.w[k]);
            ASSERT_EQ(edgeViaReader.phi, edgeDirect.phi);
            ASSERT_EQ(edgeViaReader.gradient, edgeDirect.gradient);
            ASSERT_EQ(edgeViaReader.point, edgeDirect.point);
            ASSERT_EQ(viaReader.point, direct.point);
        }
    }
    EXPECT_GT(reader.count, 64 * 4) << "the searches did not query the reader";
}
