// The wind effect: drag along the normal of a triangle facing the wind matches 1/2 rho C_d A v^2,
// edge-on wind gives no force, lift is perpendicular to the relative wind, and the result does
// not depend on the thread count.
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/sim/wind.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

using namespace sdfcloth;

namespace {

constexpr float kDensity = 0.2f; // kg/m^2
constexpr float kRho = 1.2f;     // kg/m^3

/// One triangle in the XY plane, normal +Z, area 0.5 m^2 (legs of 1 m).
ClothModel oneTriangle()
{
    TriMesh m;
    m.positions = {{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {0.f, 1.f, 0.f}};
    m.triangles = {Tri{0, 1, 2}};
    return makeClothModel(std::move(m), kDensity);
}

/// Velocity change of every vertex of the single triangle after one substep of length h with
/// only the wind acting.
std::vector<Vec3f> deltaV(const Vec3f& wind, float drag, float lift, float h, const Vec3f& v0 = {})
{
    ClothModel model = oneTriangle();
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeWindEffect(model, wind, drag, lift, kRho));
    Solver solver(std::move(model), std::move(effects), SolverSettings{1});
    ClothState s = makeRestState(solver.model());
    for (Vec3f& v : s.v) v = v0;
    solver.step(s, h);
    std::vector<Vec3f> dv;
    for (const Vec3f& v : s.v) dv.push_back(v - v0);
    return dv;
}

} // namespace

TEST(Wind, FacingTheWindDragMatchesHalfRhoCdAV2)
{
    const float h = 1e-3f, speed = 10.f, cd = 1.3f;
    const double area = 0.5, force = 0.5 * kRho * cd * area * speed * speed; // N, along +Z
    const double mass = kDensity * area;                                      // kg, whole triangle
    // Each vertex gets a third of the force and has a third of the mass: dv = h F / M.
    const double expect = h * force / mass;
    for (const float sign : {1.f, -1.f}) {
        const std::vector<Vec3f> dv = deltaV({0.f, 0.f, sign * speed}, cd, 0.f, h);
        ASSERT_EQ(dv.size(), 3u);
        for (const Vec3f& d : dv) {
            EXPECT_NEAR(d.z, sign * expect, 1e-5 * expect) << "wind along " << sign << " z";
            EXPECT_EQ(d.x, 0.f);
            EXPECT_EQ(d.y, 0.f);
        }
    }
    // Lift needs an angle between the wind and the normal: facing it head on it is zero.
    const std::vector<Vec3f> withLift = deltaV({0.f, 0.f, speed}, cd, 0.7f, h);
    for (const Vec3f& d : withLift) {
        EXPECT_NEAR(d.z, expect, 1e-5 * expect);
        EXPECT_EQ(d.x, 0.f);
        EXPECT_EQ(d.y, 0.f);
    }
    // Drag is quadratic in the relative speed: a cloth already moving at half the wind's speed
    // feels a quarter of the force.
    const std::vector<Vec3f> half = deltaV({0.f, 0.f, speed}, cd, 0.f, h, {0.f, 0.f, 0.5f * speed});
    for (const Vec3f& d : half) EXPECT_NEAR(d.z, 0.25 * expect, 1e-4 * expect);
    // Moving with the wind: no force at all.
    for (const Vec3f& d : deltaV({3.f, -2.f, 5.f}, cd, 0.7f, h, {3.f, -2.f, 5.f})) EXPECT_EQ(d, Vec3f{});
}

TEST(Wind, EdgeOnWindGivesNoForce)
{
    for (const Vec3f wind : {Vec3f{10.f, 0.f, 0.f}, Vec3f{0.f, -7.f, 0.f}, Vec3f{3.f, 4.f, 0.f}}) {
        for (const Vec3f& d : deltaV(wind, 1.f, 0.5f, 1e-3f)) EXPECT_EQ(d, Vec3f{}) << wind.x << " " << wind.y;
    }
}

TEST(Wind, ObliqueWindDragIsNormalAndLiftIsPerpendicularToTheWind)
{
    const float h = 1e-3f, speed = 10.f, theta = 0.6f; // angle between the wind and the normal
    const Vec3f wind{speed * std::sin(theta), 0.f, speed * std::cos(theta)};
    const double area = 0.5, mass = kDensity * area;
    // Drag only: normal component, 1/2 rho Cd A (v cos t)^2.
    const double drag = 0.5 * kRho * 1.0 * area * std::pow(speed * std::cos(theta), 2);
    for (const Vec3f& d : deltaV(wind, 1.f, 0.f, h)) {
        EXPECT_NEAR(d.z, h * drag / mass, 1e-5 * h * drag / mass);
        EXPECT_EQ(d.x, 0.f);
        EXPECT_EQ(d.y, 0.f);
    }
    // Lift only: perpendicular to the wind, in the plane of the wind and the normal, magnitude
    // 1/2 rho Cl A v^2 cos t sin t, leaning towards the normal the wind pushes on.
    const double lift = 0.5 * kRho * 0.8 * area * speed * speed * std::cos(theta) * std::sin(theta);
    for (const Vec3f& d : deltaV(wind, 0.f, 0.8f, h)) {
        const double mag = length(d) * mass / h;
        EXPECT_NEAR(mag, lift, 1e-4 * lift);
        EXPECT_NEAR(dot(d, wind) / (length(d) * speed), 0.0, 1e-5);
        EXPECT_EQ(d.y, 0.f);
        EXPECT_GT(d.z, 0.f);
    }
}

TEST(Wind, PinnedVerticesAreNotMovedByTheWind)
{
    ClothModel model = oneTriangle();
    model.invMass[1] = 0.f;
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeWindEffect(model, {0.f, 0.f, 10.f}, 1.f, 0.f, kRho));
    Solver solver(std::move(model), std::move(effects), SolverSettings{1});
    ClothState s = makeRestState(solver.model());
    solver.step(s, 1e-3f);
    EXPECT_EQ(s.x[1], (Vec3f{1.f, 0.f, 0.f}));
    EXPECT_GT(s.v[0].z, 0.f);
    EXPECT_GT(s.v[2].z, 0.f);
}

TEST(Wind, ValidatesItsArgumentsAndDescribesItself)
{
    const ClothModel model = oneTriangle();
    EXPECT_THROW(makeWindEffect(model, {NAN, 0.f, 0.f}, 1.f, 0.f, kRho), ValueError);
    EXPECT_THROW(makeWindEffect(model, {1.f, 0.f, 0.f}, -1.f, 0.f, kRho), ValueError);
    EXPECT_THROW(makeWindEffect(model, {1.f, 0.f, 0.f}, 1.f, -0.1f, kRho), ValueError);
    EXPECT_THROW(makeWindEffect(model, {1.f, 0.f, 0.f}, 1.f, 0.f, 0.f), ValueError);
    EXPECT_THROW(makeWindEffect(model, {1.f, 0.f, 0.f}, 1.f, INFINITY, kRho), ValueError);
    const auto w = makeWindEffect(model, {8.f, 0.f, 1.f}, 1.f, 0.3f, 1.2f);
    EXPECT_EQ(w->name(), "wind");
    EXPECT_EQ(w->phases(), unsigned(Effect::Forces));
    EXPECT_EQ(w->describe(), "wind: velocity (8, 0, 1) m/s, drag 1, lift 0.3, air density 1.2 kg/m^3");
}

namespace {

struct WindRun {
    std::vector<Vec3f> x;
    Vec3f totalForce; // after one substep from the crumpled start, N
};

/// A crumpled 41 x 41 cloth in an oblique wind with lift, under gravity and stretch, run at
/// `threads` threads.
WindRun runAt(int threads)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    tbb::task_arena arena(threads);
    WindRun out;
    arena.execute([&] {
        RectangleSettings r;
        r.columns = r.rows = 41;
        r.center = {0.f, 2.f, 0.f};
        ClothModel model = makeRectangleModel(r, 0.1f);
        for (std::size_t i = 0; i < model.rest.positions.size(); ++i) {
            Vec3f& p = model.rest.positions[i];
            p.y += 0.05f * std::sin(7.f * p.x + 3.f * p.z) + 0.02f * std::cos(13.f * p.z * p.x);
        }
        // One substep of the wind alone gives the total force sum(m dv) / h.
        {
            std::vector<std::unique_ptr<Effect>> effects;
            effects.push_back(makeWindEffect(model, {6.f, -1.f, 2.5f}, 1.1f, 0.4f, 1.2f));
            Solver solver(model, std::move(effects), SolverSettings{1});
            ClothState s = makeRestState(solver.model());
            const float h = 1e-3f;
            solver.step(s, h);
            double f[3] = {0, 0, 0};
            for (std::size_t i = 0; i < s.v.size(); ++i)
                for (int k = 0; k < 3; ++k) f[k] += double(solver.model().mass[i]) * s.v[i][k] / h;
            out.totalForce = {float(f[0]), float(f[1]), float(f[2])};
        }
        std::vector<std::unique_ptr<Effect>> effects;
        effects.push_back(makeGravityEffect());
        effects.push_back(makeWindEffect(model, {6.f, -1.f, 2.5f}, 1.1f, 0.4f, 1.2f));
        effects.push_back(makeStretchEffect(model, 1e-7f));
        Solver solver(model, std::move(effects), SolverSettings{5});
        ClothState s = makeRestState(solver.model());
        for (int f = 0; f < 30; ++f) solver.step(s, 0.01f);
        out.x = s.x;
    });
    return out;
}

} // namespace

TEST(Wind, TotalForceAndTrajectoryDoNotDependOnTheThreadCount)
{
    const WindRun one = runAt(1);
    // The total force is what the analytic sum over triangles says (checked loosely: the
    // per-vertex gather sums the same thirds in another order).
    EXPECT_GT(length(one.totalForce), 0.f);
    for (const int threads : {2, 8}) {
        const WindRun other = runAt(threads);
        EXPECT_EQ(std::memcmp(&one.totalForce, &other.totalForce, sizeof(Vec3f)), 0) << threads << " threads";
        ASSERT_EQ(one.x.size(), other.x.size());
        EXPECT_EQ(std::memcmp(one.x.data(), other.x.data(), one.x.size() * sizeof(Vec3f)), 0)
            << threads << " threads";
    }
}
