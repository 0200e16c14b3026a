// Vertex contacts against SDF colliders: resting penetration, friction, moving colliders.
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sdfcloth;

namespace {

Solver dropOn(SdfPtr sdf, const ColliderSettings& cs, float y = 1.2f, int n = 21)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.width = r.height = 1.f;
    r.center = {0.f, y, 0.f};
    ClothModel model = makeRectangleModel(r, 0.2f);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeGravityEffect());
    effects.push_back(makeVertexColliderEffect(model, std::move(sdf), cs));
    return Solver(std::move(model), std::move(effects));
}

} // namespace

TEST(VertexCollider, VerticesComeToRestOnASphereWithinThickness)
{
    const float radius = 0.5f;
    const auto sphere = std::make_shared<SphereSdf>(Vec3f{0, 0, 0}, radius);
    ColliderSettings cs;
    cs.thickness = 0.01f;
    cs.friction = 0.5f;
    Solver solver = dropOn(sphere, cs);
    ClothState s = makeRestState(solver.model());
    float maxPen = 0.f;
    for (int i = 0; i < 300; ++i) {
        solver.step(s, 0.01f);
        for (const Vec3f& x : s.x) maxPen = std::max(maxPen, cs.thickness - sphere->wsValue(x));
    }
    // Each vertex ends a substep at phi >= thickness: the end-of-step penetration of the
    // thickness shell is round-off.
    EXPECT_LE(maxPen, 1e-5f);
    // Vertices above the sphere rest on it (phi ~ thickness), at rest.
    const std::size_t centre = 10 * 21 + 10;
    EXPECT_NEAR(sphere->wsValue(s.x[centre]), cs.thickness, 1e-4f);
    EXPECT_LT(length(s.v[centre]), 1e-3f);
}

TEST(VertexCollider, FrictionHoldsOnASlopeOrLetsGo)
{
    // A 20-degree slope: tan(20) = 0.36. mu = 0.6 holds, mu = 0.1 slides.
    const float a = 20.f * 3.14159265f / 180.f;
    const auto slope = std::make_shared<PlaneSdf>(Vec3f{-std::sin(a), std::cos(a), 0.f}, 0.f);
    for (const float mu : {0.6f, 0.1f}) {
        ColliderSettings cs;
        cs.thickness = 0.f;
        cs.friction = mu;
        Solver solver = dropOn(slope, cs, 0.02f, 3);
        ClothState s = makeRestState(solver.model());
        // Start on the slope surface.
        for (Vec3f& x : s.x) x.y = std::tan(a) * x.x;
        for (int i = 0; i < 100; ++i) solver.step(s, 0.01f);
        const float moved = std::fabs(s.x[4].x - solver.model().rest.positions[4].x);
        if (mu > std::tan(a)) EXPECT_LT(moved, 1e-3f) << mu;
        else EXPECT_GT(moved, 0.1f) << mu;
    }
}

TEST(VertexCollider, AMovingColliderPushesAndDragsTheCloth)
{
    // A plane rising at 1 m/s from y = 0 under a cloth lying on it carries the cloth up.
    const auto floor = std::make_shared<PlaneSdf>(Vec3f{0, 1, 0}, 0.f);
    ColliderSettings cs;
    cs.thickness = 0.f;
    cs.friction = 1.f;
    cs.motion = RigidTrack({RigidKey{0.0, {0, 0, 0}, {}}, RigidKey{1.0, {0.3f, 1, 0}, {}}});
    Solver solver = dropOn(floor, cs, 0.f, 3);
    ClothState s = makeRestState(solver.model());
    for (int i = 0; i < 50; ++i) solver.step(s, 0.01f);
    EXPECT_GE(s.x[4].y, 0.5f - 1e-4f); // at or above the plane, which is at y = 0.5 now
    EXPECT_NEAR(s.x[4].x - solver.model().rest.positions[4].x, 0.15f, 0.02f); // dragged along x by friction
}

TEST(VertexCollider, RejectsBadSettings)
{
    const ClothModel m = makeRectangleModel(RectangleSettings{}, 0.1f);
    const auto s = std::make_shared<SphereSdf>(Vec3f{}, 1.f);
    ColliderSettings bad;
    bad.thickness = -1.f;
    EXPECT_THROW(makeVertexColliderEffect(m, s, bad), ValueError);
    EXPECT_THROW(makeVertexColliderEffect(m, nullptr, ColliderSettings{}), ValueError);
}
