// Colliders: vertex contacts (resting penetration, friction, moving colliders), contacts inside
// edges and faces, and the three contact responses.
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/damping.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <sdfcloth/sim/stretch.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

using namespace sdfcloth;

namespace {

Solver dropOn(SdfPtr sdf, const ColliderSettings& cs, float y = 1.2f, int n = 21, bool vertexOnly = true)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.width = r.height = 1.f;
    r.center = {0.f, y, 0.f};
    ClothModel model = makeRectangleModel(r, 0.2f);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeGravityEffect());
    effects.push_back(vertexOnly ? makeVertexColliderEffect(model, std::move(sdf), cs)
                                 : makeColliderEffect(model, std::move(sdf), cs));
    return Solver(std::move(model), std::move(effects));
}

/// An n x n cloth of RectangleSettings' default size at height y (m), inextensible (stretch at
/// zero compliance), under gravity, against `sdf` with every contact kind cs allows.
Solver inextensibleDrop(SdfPtr sdf, const ColliderSettings& cs, int n, float y)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.center = {0.f, y, 0.f};
    ClothModel model = makeRectangleModel(r, 0.1f);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeGravityEffect());
    effects.push_back(makeStretchEffect(model, 0.f));
    effects.push_back(makeColliderEffect(model, std::move(sdf), cs));
    return Solver(std::move(model), std::move(effects));
}

/// Max over the cloth's triangles of the true-surface penetration max(0, -phi), sampled on a
/// dense barycentric grid (not just at vertices).
float densePenetration(const Sdf& sdf, const ClothModel& m, const ClothState& s, int samples = 12)
{
    float worst = 0.f;
    for (const Tri& t : m.rest.triangles) {
        for (int i = 0; i <= samples; ++i) {
            for (int j = 0; i + j <= samples; ++j) {
                const float a = float(i) / samples, b = float(j) / samples;
                const Vec3f p = s.x[t[0]] * (1.f - a - b) + s.x[t[1]] * a + s.x[t[2]] * b;
                worst = std::max(worst, -sdf.wsValue(p));
            }
        }
    }
    return worst;
}

} // namespace

TEST(VertexCollider, VerticesComeToRestOnASphereWithinThickness)
{
    const float radius = 0.5f;
    const auto sphere = std::make_shared<SphereSdf>(Vec3f{0, 0, 0}, radius);
    ColliderSettings cs;
    cs.detect.thickness = 0.01f;
    cs.staticFriction = cs.dynamicFriction = 0.5f;
    Solver solver = dropOn(sphere, cs);
    ClothState s = makeRestState(solver.model());
    float maxPen = 0.f;
    for (int i = 0; i < 300; ++i) {
        solver.step(s, 0.01f);
        for (const Vec3f& x : s.x) maxPen = std::max(maxPen, cs.detect.thickness - sphere->wsValue(x));
    }
    // Each vertex ends a substep at phi >= thickness: the end-of-step penetration of the
    // thickness shell is round-off.
    EXPECT_LE(maxPen, 1e-5f);
    // Vertices above the sphere rest on it (phi ~ thickness), at rest.
    const std::size_t centre = 10 * 21 + 10;
    EXPECT_NEAR(sphere->wsValue(s.x[centre]), cs.detect.thickness, 1e-4f);
    EXPECT_LT(length(s.v[centre]), 1e-3f);
}

TEST(VertexCollider, FrictionHoldsOnASlopeOrLetsGo)
{
    // A 20-degree slope: tan(20) = 0.36. mu = 0.6 holds, mu = 0.1 slides.
    const float a = 20.f * 3.14159265f / 180.f;
    const auto slope = std::make_shared<PlaneSdf>(Vec3f{-std::sin(a), std::cos(a), 0.f}, 0.f);
    for (const float mu : {0.6f, 0.1f}) {
        ColliderSettings cs;
        cs.detect.thickness = 0.f;
        cs.staticFriction = cs.dynamicFriction = mu;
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

TEST(Collider, FrictionHoldsAStripOverARodAsTheCapstanEquationSays)
{
    // A 0.8 m strip dropped off-centre over a horizontal rod (r 5 cm) hangs 0.22 m on one side
    // and 0.42 m on the other: tension ratio 1.9. Over half a turn friction holds up to
    // exp(mu pi): mu = 0.6 (6.6) holds it, mu = 0.1 (1.37) lets it slide off. "split"'s
    // velocity-level friction must hold as position friction does: applied to the velocity
    // only, it stops the sliding from the next substep on, and the strip creeps (2.3 mm/s with
    // edge and face contacts).
    const auto rod = std::make_shared<CapsuleSdf>(Vec3f{0.f, 0.f, -0.2f}, Vec3f{0.f, 0.f, 0.2f}, 0.05f);
    for (const ContactResponse response : {ContactResponse::Pbd, ContactResponse::Split}) {
        for (const ContactSet set : {ContactSet::Vertex, ContactSet::VertexEdgeFace}) {
            for (const float mu : {0.6f, 0.1f}) {
                ColliderSettings cs;
                cs.response = response;
                cs.detect.set = set;
                cs.detect.thickness = 0.005f;
                cs.staticFriction = cs.dynamicFriction = mu;
                RectangleSettings r;
                r.columns = 41;
                r.rows = 3;
                r.width = 0.8f;
                r.height = 0.04f;
                r.center = {0.1f, 0.07f, 0.f};
                ClothModel model = makeRectangleModel(r, 0.1f);
                std::vector<std::unique_ptr<Effect>> effects;
                effects.push_back(makeGravityEffect());
                effects.push_back(makeStretchEffect(model, 0.f));
                effects.push_back(makeDampingEffect(2.f));
                effects.push_back(makeColliderEffect(model, rod, cs));
                Solver solver(std::move(model), std::move(effects));
                ClothState s = makeRestState(solver.model());
                for (int i = 0; i < 200; ++i) solver.step(s, 0.01f);
                // The vertex on top of the rod now, and how far it slides over the next second
                // (the hanging ends may still swing; the top only moves if the strip slides).
                std::size_t top = 0;
                for (std::size_t i = 1; i < s.x.size(); ++i)
                    if (s.x[i].y > s.x[top].y) top = i;
                const Vec3f before = s.x[top];
                for (int i = 0; i < 100; ++i) solver.step(s, 0.01f);
                const float drift = length(s.x[top] - before);
                const std::string what = std::string(toString(response)) + " " + toString(set) + " mu " + std::to_string(mu);
                if (mu < 0.5f) EXPECT_GT(drift, 1.f) << what; // slid off and fell
                else if (response == ContactResponse::Split || set == ContactSet::Vertex) EXPECT_LT(drift, 1e-3) << what;
                // "pbd" with edge and face contacts creeps 2.4 mm/s here (method.md, Limitations).
                else EXPECT_LT(drift, 1e-2) << what;
            }
        }
    }
}

TEST(VertexCollider, AMovingColliderPushesAndDragsTheCloth)
{
    // A plane rising at 1 m/s from y = 0 under a cloth lying on it carries the cloth up.
    const auto floor = std::make_shared<PlaneSdf>(Vec3f{0, 1, 0}, 0.f);
    ColliderSettings cs;
    cs.detect.thickness = 0.f;
    cs.staticFriction = cs.dynamicFriction = 1.f;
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
    bad.detect.thickness = -1.f;
    EXPECT_THROW(makeVertexColliderEffect(m, s, bad), ValueError);
    EXPECT_THROW(makeVertexColliderEffect(m, nullptr, ColliderSettings{}), ValueError);
    // One check for every field, the detection's included, keyed as scene files name them.
    EXPECT_FALSE(ColliderSettings{}.check().has_value());
    ColliderSettings c;
    c.detect.search.stepSize = -1.f;
    ASSERT_TRUE(c.check().has_value());
    EXPECT_EQ(c.check()->key, "search.step_size");
    c = {};
    c.dynamicFriction = -0.5f;
    EXPECT_EQ(c.check()->key, "dynamic_friction");
    c = {};
    c.maxDepenetrationSpeed = INFINITY; // no cap
    EXPECT_FALSE(c.check().has_value());
    c.maxDepenetrationSpeed = 0.f;
    try {
        makeColliderEffect(m, s, c);
        ADD_FAILURE() << "no throw";
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "collider: max_depenetration_speed: must be > 0, got 0");
    }
}

TEST(Collider, SplitSetsTheContactPointVelocityOfAFaceContact)
{
    // eq. 5 through the effect: one triangle over a sphere's top, the sphere right under its
    // centroid, the corners far above it. Only the face contact acts.
    TriMesh tri;
    tri.positions = {{-1.f, 0.f, -1.f}, {1.f, 0.f, -1.f}, {0.f, 0.f, 1.f}};
    tri.triangles = {{0, 2, 1}};
    const ClothModel model = makeClothModel(tri, 0.1f);
    const Vec3f centroid{0.f, 0.f, -1.f / 3.f};
    const float h = 0.002f;
    const Vec3f n{0.f, 1.f, 0.f};
    const auto pointOf = [](const std::vector<Vec3f>& a) { return (a[0] + a[1] + a[2]) * (1.f / 3.f); };
    ColliderSettings cs;
    cs.detect.thickness = 0.002f;
    cs.staticFriction = cs.dynamicFriction = 0.f;
    cs.response = ContactResponse::Split;
    cs.detect.margin = 0.02f;
    cs.detect.elementSlack = 0.f; // the face contact holds the full thickness
    const auto substep = [&](ColliderEffect& e, ClothState& s) {
        const SubstepContext ctx{h, h, 0};
        e.project(model, s, ctx);
        e.solveVelocities(model, s, ctx);
    };
    {
        // Approaching from 1 cm above the shell at 10 m/s: no projection (C > 0), and the
        // point's velocity becomes exactly v_t - C/h n, which lands it on the shell.
        const auto sphere = std::make_shared<SphereSdf>(centroid - Vec3f{0.f, 0.3f + cs.detect.thickness + 0.01f, 0.f}, 0.3f);
        auto effect = makeColliderEffect(model, sphere, cs);
        ASSERT_EQ(effect->phases(), unsigned(Effect::Constraints | Effect::Velocities));
        ClothState s = makeRestState(model);
        const Vec3f v0{0.3f, -10.f, 0.1f};
        std::fill(s.v.begin(), s.v.end(), v0);
        substep(*effect, s);
        ASSERT_EQ(effect->stats().detect.faceContacts, 1u);
        ASSERT_EQ(effect->stats().detect.vertexContacts, 0u);
        const float C = sphere->wsValue(centroid) - cs.detect.thickness;
        EXPECT_NEAR(C, 0.01f, 1e-6f);
        const Vec3f expected = (v0 - n * dot(v0, n)) - n * (C / h);
        const Vec3f vp = pointOf(s.v);
        EXPECT_NEAR(length(vp - expected), 0.f, 1e-4f) << vp.x << " " << vp.y << " " << vp.z;
        EXPECT_EQ(pointOf(s.x), pointOf(makeRestState(model).x)) << "a point above the shell is not projected";
    }
    {
        // 1 cm below the shell, moving in: projected onto the shell, its normal velocity
        // replaced by -C/h = 0 there (C after the projection), the tangential part kept.
        // The point starts inside the solid itself (phi = -5 mm = -thickness, the threshold of
        // the depenetration cap, ColliderSettings::maxDepenetrationSpeed): the cap off, so the
        // test is about the projection alone.
        const auto sphere = std::make_shared<SphereSdf>(centroid - Vec3f{0.f, 0.3f + cs.detect.thickness - 0.01f, 0.f}, 0.3f);
        ColliderSettings uncapped = cs;
        uncapped.maxDepenetrationSpeed = INFINITY;
        auto effect = makeColliderEffect(model, sphere, uncapped);
        ClothState s = makeRestState(model);
        const Vec3f v0{0.3f, -0.4f, 0.1f};
        std::fill(s.v.begin(), s.v.end(), v0);
        substep(*effect, s);
        EXPECT_NEAR(sphere->wsValue(pointOf(s.x)), cs.detect.thickness, 1e-5f);
        const Vec3f vp = pointOf(s.v);
        EXPECT_NEAR(length(vp - (v0 - n * dot(v0, n))), 0.f, 1e-5f) << vp.x << " " << vp.y << " " << vp.z;
        // A separating point keeps its velocity.
        std::fill(s.v.begin(), s.v.end(), Vec3f{0.f, 10.f, 0.f});
        substep(*effect, s);
        for (const Vec3f& v : s.v) EXPECT_EQ(v, (Vec3f{0.f, 10.f, 0.f}));
    }
}

TEST(Collider, ACoarseClothOnARodHoldsOnlyWithEdgeAndFaceContacts)
{
    // 5 x 5 vertices over 1 m: 0.25 m cells. A 1 cm rod lies between two vertex rows, so vertex
    // contacts never see it and the cloth falls through; edge and face contacts catch it.
    const auto rod = std::make_shared<CapsuleSdf>(Vec3f{-2.f, 0.f, 0.125f}, Vec3f{2.f, 0.f, 0.125f}, 0.01f);
    float penetration[2], highest[2];
    for (int fullSet = 0; fullSet < 2; ++fullSet) {
        ColliderSettings cs;
        cs.detect.thickness = 0.005f;
        cs.detect.set = fullSet ? ContactSet::VertexEdgeFace : ContactSet::Vertex;
        cs.response = ContactResponse::Pbd;
        Solver solver = inextensibleDrop(rod, cs, 5, 0.05f);
        ClothState s = makeRestState(solver.model());
        float worst = 0.f;
        for (int i = 0; i < 30; ++i) {
            solver.step(s, 0.01f);
            worst = std::max(worst, densePenetration(*rod, solver.model(), s));
        }
        penetration[fullSet] = worst;
        highest[fullSet] = -INFINITY;
        for (const Vec3f& x : s.x) highest[fullSet] = std::max(highest[fullSet], x.y);
    }
    // Free fall for 0.3 s takes the cloth 0.44 m down; caught, it hangs over the rod's top.
    EXPECT_LT(highest[0], -0.2f) << "with vertex contacts only the cloth falls past the rod";
    EXPECT_GT(highest[1], 0.f) << "vertex+edge+face contacts must catch the cloth on the rod";
    EXPECT_LE(penetration[1], 0.002f) << "and keep the rod's surface out of every triangle";
}

TEST(Collider, OnAPlaneSplitLeavesNoNormalMotionAndVelocityJitters)
{
    // A cloth at rest on an exact plane: the split response keeps it there to round-off; the
    // "velocity" response (the paper's previous method) keeps the incoming normal velocity.
    const auto floor = std::make_shared<PlaneSdf>(Vec3f{0, 1, 0}, 0.f);
    double rms[2];
    for (int split = 0; split < 2; ++split) {
        ColliderSettings cs;
        cs.detect.thickness = 0.005f;
        cs.response = split ? ContactResponse::Split : ContactResponse::Velocity;
        Solver solver = dropOn(floor, cs, 0.005f, 11, false);
        ClothState s = makeRestState(solver.model());
        for (int i = 0; i < 50; ++i) solver.step(s, 0.01f);
        double sum = 0.0;
        int count = 0;
        for (int i = 0; i < 100; ++i) {
            const ClothState before = s;
            solver.step(s, 0.01f);
            for (std::size_t v = 0; v < s.x.size(); ++v) {
                const double dy = double(s.x[v].y) - before.x[v].y;
                sum += dy * dy;
                ++count;
            }
        }
        rms[split] = std::sqrt(sum / count);
    }
    EXPECT_GT(rms[0], 1e-6) << "the velocity response should jitter on a plane";
    EXPECT_LT(rms[1], 1e-7) << "split must leave no normal motion on an exact plane";
    EXPECT_LT(rms[1] * 100.0, rms[0]);
}

TEST(Collider, AFastClothDoesNotTunnelThroughAThinPlate)
{
    // 30 m/s onto a 2 mm plate: 6 cm per 2 ms substep, far more than the plate and its
    // thickness shells (12 mm). Without the sweep the cloth passes through in one substep.
    const auto plate = std::make_shared<BoxSdf>(Vec3f{0.f, 0.f, 0.f}, Vec3f{2.f, 0.001f, 2.f});
    for (const bool continuous : {false, true}) {
        for (const ContactResponse response : {ContactResponse::Pbd, ContactResponse::Split}) {
            ColliderSettings cs;
            cs.detect.thickness = 0.005f;
            cs.detect.continuous = continuous;
            cs.response = response;
            Solver solver = inextensibleDrop(plate, cs, 11, 0.3f);
            ClothState s = makeRestState(solver.model());
            for (Vec3f& v : s.v) v = {0.f, -30.f, 0.f};
            for (int i = 0; i < 20; ++i) solver.step(s, 0.01f);
            float lowest = INFINITY;
            for (const Vec3f& x : s.x) lowest = std::min(lowest, x.y);
            if (continuous) {
                EXPECT_GT(lowest, 0.001f) << toString(response) << ": the cloth must stay on the plate";
                EXPECT_GE(lowest, 0.001f + cs.detect.thickness * 0.9f) << toString(response);
            } else {
                EXPECT_LT(lowest, -0.1f) << toString(response) << ": without the sweep it should tunnel";
            }
        }
    }
}

TEST(Collider, AFastVertexLiftingOffTheShellIsNotHeldByTheSweep)
{
    // A cloth on the shell of a plane, thrown up at 5 m/s: 10 mm per 2 ms substep, more than
    // the 5 mm thickness, so every vertex is swept. Starting on the shell is not arriving at it:
    // a sweep that stopped the normal motion there would hold the cloth to the floor.
    const auto floor = std::make_shared<PlaneSdf>(Vec3f{0, 1, 0}, 0.f);
    for (const bool vertexOnly : {true, false}) {
        for (const ContactResponse response : {ContactResponse::Pbd, ContactResponse::Split}) {
            ColliderSettings cs;
            cs.detect.thickness = 0.005f;
            cs.response = response;
            Solver solver = dropOn(floor, cs, cs.detect.thickness, 11, vertexOnly);
            ClothState s = makeRestState(solver.model());
            for (Vec3f& v : s.v) v = {0.f, 5.f, 0.f};
            solver.step(s, 0.01f);
            // Free flight: 5 m/s * 10 ms less g (10 ms)^2 / 2 (the substeps' symplectic Euler
            // takes a little more), 49.4 mm above the start.
            for (const Vec3f& x : s.x)
                ASSERT_NEAR(x.y - cs.detect.thickness, 0.0494f, 0.0005f)
                    << toString(response) << (vertexOnly ? ", vertex contacts" : ", element contacts");
        }
    }
}

namespace {

/// A rod and a strip, both narrower than a cell of the coarse cloth below, along x at y = 0.
SdfPtr thinRod() { return std::make_shared<CapsuleSdf>(Vec3f{-2.f, 0.f, 0.f}, Vec3f{2.f, 0.f, 0.f}, 0.01f); }
SdfPtr thinStrip() { return std::make_shared<BoxSdf>(Vec3f{0.f, 0.f, 0.f}, Vec3f{2.f, 0.001f, 0.02f}); }

struct ImpactRun {
    ClothState state;
    float worstPenetration = 0.f; ///< m, true surface, densest sampled, over every frame
    float highest = -INFINITY;    ///< m, the highest vertex at the end
    std::size_t sweptContacts = 0; ///< over the frames' last substeps
};

/// 4 x 4 vertices over 1 m (1/3 m cells) at y = 0.15 m, thrown down at `speed` onto `solid`,
/// 5 frames of 10 ms at the default 5 substeps, inextensible.
ImpactRun coarseImpact(const SdfPtr& solid, float speed, bool continuous)
{
    ColliderSettings cs;
    cs.detect.continuous = continuous;
    Solver solver = inextensibleDrop(solid, cs, 4, 0.15f);
    const auto& collider = dynamic_cast<const ColliderEffect&>(*solver.effects().back());
    ImpactRun run;
    run.state = makeRestState(solver.model());
    for (Vec3f& v : run.state.v) v = {0.f, -speed, 0.f};
    for (int i = 0; i < 5; ++i) { // 50 ms: free, the cloth would fall 1 m or 2.5 m
        solver.step(run.state, 0.01f);
        run.worstPenetration = std::max(run.worstPenetration, densePenetration(*solid, solver.model(), run.state));
        run.sweptContacts += collider.stats().detect.sweptContacts;
    }
    for (const Vec3f& x : run.state.x) run.highest = std::max(run.highest, x.y);
    return run;
}

} // namespace

TEST(Collider, AFastCoarseClothDoesNotTunnelThroughARodOrStripBetweenItsVertices)
{
    // 20 and 50 m/s onto a 1 cm rod and a 2 mm x 4 cm strip lying midway between the two
    // middle vertex rows of a 1/3 m cloth (so it folds over them symmetrically instead of
    // sliding off), default substeps (2 ms: 4 and 10 cm per substep). No vertex comes near
    // either solid, so the vertex sweep never fires: without the element sweep the faces pass
    // over the solid within one substep, or end past its middle and are pushed on through, and
    // the cloth falls on. With it the cloth folds over the solid, and the true surface stays out
    // of every triangle by the contact shell.
    const SdfPtr rod = thinRod(), strip = thinStrip();
    for (const SdfPtr& solid : {rod, strip}) {
        for (const float speed : {20.f, 50.f}) {
            for (const bool continuous : {true, false}) {
                SCOPED_TRACE(std::string(solid == rod ? "rod" : "strip") + " at " + std::to_string(speed) + " m/s" +
                             (continuous ? "" : ", no sweeps"));
                const ImpactRun run = coarseImpact(solid, speed, continuous);
                if (continuous) {
                    // Caught, its highest point is on the solid (its rows fold down beside it).
                    EXPECT_GT(run.highest, -0.01f) << "the cloth tunnelled";
                    EXPECT_LE(run.worstPenetration, ColliderSettings{}.detect.thickness) << "the solid reached through a triangle";
                } else {
                    // Through, and well below (the rod at 20 m/s pushes a face it caught past its
                    // axis on through).
                    EXPECT_LT(run.highest, -0.05f) << "without the sweeps the cloth should tunnel";
                }
            }
        }
    }
}

TEST(Collider, ElementSweepsAreBitwiseIdenticalAtOneTwoAndEightThreads)
{
    std::vector<Vec3f> x[3], v[3];
    std::size_t swept = 0;
    const int threads[3] = {1, 2, 8};
    for (int k = 0; k < 3; ++k) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads[k]));
        ImpactRun run = coarseImpact(thinStrip(), 50.f, true);
        x[k] = run.state.x;
        v[k] = run.state.v;
        swept = run.sweptContacts;
    }
    EXPECT_GT(swept, 0u) << "the run must exercise the element sweep";
    for (int k = 1; k < 3; ++k) {
        EXPECT_EQ(std::memcmp(x[0].data(), x[k].data(), x[0].size() * sizeof(Vec3f)), 0) << threads[k] << " threads";
        EXPECT_EQ(std::memcmp(v[0].data(), v[k].data(), v[0].size() * sizeof(Vec3f)), 0) << threads[k] << " threads";
    }
}
