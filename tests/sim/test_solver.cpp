// The sub-stepped solver and the effects without constraints: free fall, pins, kinematic pins,
// damping, the effect list, determinism.
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/damping.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/pins.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

using namespace sdfcloth;

namespace {

ClothModel smallCloth(int n = 11)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.center = {0.f, 2.f, 0.f};
    return makeRectangleModel(r, 0.2f);
}

} // namespace

TEST(ClothModel, RectangleMassesEdgesAndHinges)
{
    const ClothModel m = smallCloth(11);
    EXPECT_EQ(m.vertexCount(), 121u);
    EXPECT_EQ(m.rest.triangles.size(), 200u);
    double total = 0.0;
    for (float w : m.mass) total += w;
    EXPECT_NEAR(total, 0.2 * 1.0 * 1.0, 1e-5); // density x area
    // Grid edges: 2 * 10 * 11 horizontal/vertical + 100 diagonals.
    EXPECT_EQ(m.edges.size(), 2u * 10u * 11u + 100u);
    // Every interior edge is a hinge: all edges minus the 40 on the border.
    EXPECT_EQ(m.hinges.size(), m.edges.size() - 40u);
    for (const auto& h : m.hinges) {
        EXPECT_NE(h[2], h[3]);
        for (int k = 0; k < 2; ++k) {
            EXPECT_NE(h[2], h[k]);
            EXPECT_NE(h[3], h[k]);
        }
    }
    EXPECT_EQ(m.gridRows, 11);
    // Triangles face u x v = +Y by default.
    for (const Tri& t : m.rest.triangles) {
        const Vec3f& a = m.rest.positions[t[0]];
        EXPECT_GT(cross(m.rest.positions[t[1]] - a, m.rest.positions[t[2]] - a).y, 0.f);
    }
    EXPECT_THROW(makeRectangleModel(RectangleSettings{}, 0.f), ValueError);
}

TEST(Solver, FreeFallMatchesTheAnalyticTrajectory)
{
    // Symplectic Euler with substep h: y(t) = y0 + v0 t - g t^2 / 2 - g t h / 2 exactly, so the
    // error is g t h / 2 and falls linearly with the substep.
    for (const int substeps : {1, 5, 20}) {
        ClothModel model = smallCloth(3);
        std::vector<std::unique_ptr<Effect>> effects;
        effects.push_back(makeGravityEffect({0.f, -9.81f, 0.f}));
        Solver solver(std::move(model), std::move(effects), SolverSettings{substeps});
        ClothState s = makeRestState(solver.model());
        for (Vec3f& v : s.v) v = {0.5f, 1.f, 0.f};
        const float dt = 0.01f;
        for (int i = 0; i < 100; ++i) solver.step(s, dt);
        const double t = 1.0, h = dt / substeps;
        const double y0 = 2.0, expectY = y0 + 1.0 * t - 0.5 * 9.81 * t * t - 0.5 * 9.81 * t * h;
        EXPECT_NEAR(s.time, 1.0, 1e-6); // 100 x 0.01f
        EXPECT_NEAR(s.x[4].y, expectY, 2e-4) << substeps;
        EXPECT_NEAR(s.x[4].x, 0.5 * t, 1e-4);
        EXPECT_NEAR(s.v[4].y, 1.0 - 9.81 * t, 1e-3);
        EXPECT_NEAR(s.x[4].y, y0 + t - 0.5 * 9.81 * t * t, 0.5 * 9.81 * t * h + 2e-4);
    }
}

TEST(Solver, PinnedVerticesDoNotMoveAtAll)
{
    ClothModel model = smallCloth(5);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeGravityEffect());
    effects.push_back(makePinEffect(model, {0, 4}));
    const Vec3f p0 = model.rest.positions[0], p4 = model.rest.positions[4];
    Solver solver(std::move(model), std::move(effects));
    EXPECT_EQ(solver.model().invMass[0], 0.f);
    ClothState s = makeRestState(solver.model());
    for (int i = 0; i < 200; ++i) solver.step(s, 0.01f);
    EXPECT_EQ(s.x[0], p0); // bitwise
    EXPECT_EQ(s.x[4], p4);
    EXPECT_EQ(s.v[0], Vec3f());
    EXPECT_LT(s.x[12].y, 0.f); // the rest fell
    ClothModel m2 = smallCloth(5);
    EXPECT_THROW(makePinEffect(m2, {25}), ValueError);
    EXPECT_THROW(makePinEffect(m2, {}), ValueError);
}

TEST(Solver, KinematicPinsFollowTheirTrackWithTheTrackVelocity)
{
    ClothModel model = smallCloth(5);
    std::vector<std::unique_ptr<Effect>> effects;
    RigidTrack track({RigidKey{0.0, {0, 0, 0}, {}}, RigidKey{1.0, {0.5f, 0, 0}, {}}});
    effects.push_back(makePinEffect(model, {0, 1, 2, 3, 4}, track));
    const Vec3f p2 = model.rest.positions[2];
    Solver solver(std::move(model), std::move(effects));
    ClothState s = makeRestState(solver.model());
    for (int i = 0; i < 50; ++i) solver.step(s, 0.01f);
    EXPECT_NEAR(s.x[2].x, p2.x + 0.25f, 1e-5f);
    EXPECT_NEAR(s.v[2].x, 0.5f, 1e-3f); // v = (x - xPrev) / h: the handle's own speed
    for (int i = 0; i < 100; ++i) solver.step(s, 0.01f);
    EXPECT_NEAR(s.x[2].x, p2.x + 0.5f, 1e-5f); // held at the last key
    // Rotation keys: 90 degrees about Y maps +X to -Z.
    const RigidTrack rot({RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{1.0, {}, {0, 90, 0}}});
    const Vec3f q = rot.at(1.0).apply({1, 0, 0});
    EXPECT_NEAR(q.x, 0.f, 1e-6f);
    EXPECT_NEAR(q.z, -1.f, 1e-6f);
    EXPECT_THROW(RigidTrack({RigidKey{1.0, {}, {}}, RigidKey{1.0, {}, {}}}), ValueError);
}

TEST(Solver, DampingDecaysAsExpWhateverTheSubsteps)
{
    for (const int substeps : {1, 7}) {
        ClothModel model = smallCloth(3);
        std::vector<std::unique_ptr<Effect>> effects;
        effects.push_back(makeDampingEffect(2.f));
        Solver solver(std::move(model), std::move(effects), SolverSettings{substeps});
        ClothState s = makeRestState(solver.model());
        for (Vec3f& v : s.v) v = {1.f, 0.f, 0.f};
        for (int i = 0; i < 50; ++i) solver.step(s, 0.01f);
        EXPECT_NEAR(s.v[0].x, std::exp(-2.f * 0.5f), 1e-4f) << substeps;
    }
    EXPECT_THROW(makeDampingEffect(-1.f), ValueError);
}

TEST(Solver, RunsOnlyTheEffectsItWasGivenAndExplainsThem)
{
    ClothModel model = smallCloth(3);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeGravityEffect());
    Solver solver(std::move(model), std::move(effects));
    ASSERT_EQ(solver.effects().size(), 1u);
    EXPECT_EQ(solver.effects()[0]->name(), "gravity");
    const std::string e = solver.explain();
    EXPECT_NE(e.find("1. gravity: acceleration (0, -9.81, 0) m/s^2"), std::string::npos) << e;
    EXPECT_EQ(e.find("2."), std::string::npos) << e;
    // No effects at all: nothing moves.
    Solver still(smallCloth(3), {});
    ClothState s = makeRestState(still.model());
    const auto before = s.x;
    still.step(s, 0.01f);
    EXPECT_EQ(s.x, before);
    EXPECT_THROW(still.step(s, 0.f), ValueError);
    EXPECT_THROW(Solver(smallCloth(3), {}, SolverSettings{0}), ValueError);
}

TEST(Solver, BitwiseDeterministicAcrossThreadCounts)
{
    const auto run = [](int threads) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
        ClothModel model = smallCloth(101);
        std::vector<std::unique_ptr<Effect>> effects;
        effects.push_back(makeGravityEffect());
        effects.push_back(makeDampingEffect(0.5f));
        effects.push_back(makePinEffect(model, {0, 100}));
        Solver solver(std::move(model), std::move(effects));
        ClothState s = makeRestState(solver.model());
        for (int i = 0; i < 20; ++i) solver.step(s, 0.01f);
        return s.x;
    };
    EXPECT_EQ(run(1), run(2));
    EXPECT_EQ(run(1), run(8));
}
