// JitterMeter (sim/jitter.h) on synthetic states with known answers, and the paper's claim on
// the shipped drag scene: the velocity split (eq. 5) removes the normal jitter of the
// "previous method" while the cloth slides the same.
#include "util/test_paths.h"

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <vector>

using namespace sdfcloth;

namespace {

constexpr float kThickness = 0.005f;
constexpr float kSaturatedBand = 0.007f; // a baked band's reach, under the contact distance

ClothModel smallCloth(int n = 3)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.width = r.height = 0.2f;
    r.center = {0.f, kThickness, 0.f};
    return makeRectangleModel(r, 0.1f);
}

std::unique_ptr<ColliderEffect> groundCollider(const ClothModel& model, std::optional<RigidTrack> motion = {})
{
    ColliderSettings cs;
    cs.detect.thickness = kThickness;
    cs.motion = std::move(motion);
    return makeColliderEffect(model, std::make_shared<PlaneSdf>(Vec3f{0, 1, 0}, 0.f), cs);
}

} // namespace

TEST(JitterMeter, OscillationAlongTheNormalGivesItsAmplitude)
{
    const ClothModel model = smallCloth();
    const auto collider = groundCollider(model);
    JitterSettings js;
    js.traceVertex = 4;
    JitterMeter meter(model.vertexCount(), *collider, js);
    EXPECT_FLOAT_EQ(meter.contactThreshold(), 2.f * kThickness);

    const double a = 1e-3;  // m, resting height +- a
    const double dx = 0.01; // m per step, sliding along x
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 10; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            s.x[i].y = float(kThickness + ((k % 2) ? -a : a));
            s.x[i].x = model.rest.positions[i].x + float(dx * k);
        }
        const JitterStep& st = meter.observe(s, k);
        EXPECT_EQ(st.contactVertices, model.vertexCount());
        if (k == 0) {
            EXPECT_EQ(st.motionSamples, 0u);
            EXPECT_FALSE(st.inWindow);
            continue;
        }
        EXPECT_EQ(st.motionSamples, model.vertexCount());
        EXPECT_NEAR(st.rmsNormalMotionM, 2 * a, 1e-7);
        EXPECT_NEAR(st.peakNormalMotionM, 2 * a, 1e-7);
        EXPECT_NEAR(st.meanTangentialMotionM, dx, 1e-6);
        if (k >= 2) {
            EXPECT_EQ(st.secondDiffSamples, model.vertexCount());
            EXPECT_NEAR(st.rmsPhiSecondDiffM, 4 * a, 1e-7);
        } else {
            EXPECT_EQ(st.secondDiffSamples, 0u);
        }
        EXPECT_TRUE(st.hasTrace);
        EXPECT_NEAR(st.tracePhiM, kThickness + ((k % 2) ? -a : a), 1e-7);
        EXPECT_FLOAT_EQ(st.tracePositionM.x, s.x[4].x);
        EXPECT_FLOAT_EQ(st.maxPenetrationM, 0.f);
    }
    const JitterSummary& w = meter.summary();
    EXPECT_EQ(w.steps, 10u);
    EXPECT_EQ(w.motionSamples, 10u * model.vertexCount());
    EXPECT_NEAR(w.rmsNormalMotionM, 2 * a, 1e-7);
    EXPECT_NEAR(w.peakNormalMotionM, 2 * a, 1e-7);
    EXPECT_NEAR(w.rmsPhiSecondDiffM, 4 * a, 1e-7);
    EXPECT_NEAR(w.meanTangentialMotionM, dx, 1e-6);
    EXPECT_NEAR(w.meanContactVertices, double(model.vertexCount()), 1e-12);
    EXPECT_NE(w.describe().find("normal motion RMS"), std::string::npos);
}

// The lag-1 correlation of normal motion separates motion that reverses (jitter) from motion
// that keeps its direction (creep, settling), which RMS normal motion counts alike: the bunny
// long run's jitter was the first kind (docs/robustness.md).
TEST(JitterMeter, Lag1CorrelationTellsJitterFromCreep)
{
    const ClothModel model = smallCloth();
    const auto run = [&](const auto& height, int steps, JitterMeter* meter) {
        ClothState s = makeRestState(model);
        for (int k = 0; k <= steps; ++k) {
            s.time = 0.01 * k;
            for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = float(height(k, i));
            meter->observe(s, k);
        }
    };
    const auto collider = groundCollider(model);
    const double a = 1e-4; // m

    JitterMeter shaking(model.vertexCount(), *collider);
    run([&](int k, std::size_t) { return kThickness + ((k % 2) ? -a : a); }, 20, &shaking);
    EXPECT_NEAR(shaking.summary().normalMotionLag1, -1.0, 1e-9);
    EXPECT_EQ(shaking.summary().lagSamples, 19u * model.vertexCount()); // none at the first motion step
    EXPECT_EQ(shaking.steps()[1].lagSamples, 0u);
    EXPECT_NEAR(shaking.steps()[5].normalMotionLag1, -1.0, 1e-9);

    // Creeping into the shell at a constant 10 um per step: the same RMS normal motion as a
    // 5 um shake, and the opposite sign.
    JitterMeter creeping(model.vertexCount(), *collider);
    run([&](int k, std::size_t) { return kThickness + 1e-3 - 1e-5 * k; }, 20, &creeping);
    EXPECT_NEAR(creeping.summary().rmsNormalMotionM, 1e-5, 1e-8);
    EXPECT_NEAR(creeping.summary().normalMotionLag1, 1.0, 1e-6);

    // Independent noise about a fixed rest height: dn_k = e_k - e_{k-1} correlates -1/2 with
    // dn_{k-1}.
    std::uint32_t seed = 12345u;
    std::vector<std::vector<double>> noise(2001, std::vector<double>(model.vertexCount()));
    for (auto& row : noise)
        for (double& e : row) {
            seed = seed * 1664525u + 1013904223u;
            e = a * (double(seed >> 8) / double(1u << 24) - 0.5);
        }
    JitterMeter noisy(model.vertexCount(), *collider);
    run([&](int k, std::size_t i) { return kThickness + noise[std::size_t(k)][i]; }, 2000, &noisy);
    EXPECT_NEAR(noisy.summary().normalMotionLag1, -0.5, 0.05);

    // Pooled over the steps, as the stability suite pools its windows: the whole run is the
    // summary (its window starts at 0), a part of it is nearly the same, nothing is nullopt.
    const auto all = pooledNormalMotionLag1(noisy.steps(), 0.0, 1e9);
    ASSERT_TRUE(all.has_value());
    EXPECT_NEAR(*all, noisy.summary().normalMotionLag1, 1e-12);
    const auto part = pooledNormalMotionLag1(noisy.steps(), 10.0, 20.0);
    ASSERT_TRUE(part.has_value());
    EXPECT_NEAR(*part, -0.5, 0.08);
    EXPECT_FALSE(pooledNormalMotionLag1(noisy.steps(), 100.0, 200.0).has_value());
    EXPECT_NE(noisy.summary().describe().find("lag-1 correlation -0."), std::string::npos);

    // It is meter state: a meter restored mid-run goes on to the same bits.
    JitterMeter first(model.vertexCount(), *collider), second(model.vertexCount(), *collider);
    const auto height = [&](int k, std::size_t i) { return kThickness + noise[std::size_t(k)][i]; };
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 40; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = float(height(k, i));
        first.observe(s, k);
        if (k == 20) second.restoreState(first.saveState());
        if (k > 20) second.observe(s, k);
    }
    EXPECT_EQ(first.summary().normalMotionLag1, second.summary().normalMotionLag1);
    EXPECT_EQ(first.steps().back().lagProductM2, second.steps().back().lagProductM2);
}

TEST(JitterMeter, VerticesOutOfContactAreIgnored)
{
    const ClothModel model = smallCloth();
    const auto collider = groundCollider(model);
    JitterMeter meter(model.vertexCount(), *collider);
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 4; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = kThickness;
        // Vertex 0 jumps about well above the contact distance; vertex 1 goes in and out.
        s.x[0].y = (k % 2) ? 0.5f : 0.3f;
        s.x[1].y = (k % 2) ? 0.5f : kThickness;
        const JitterStep& st = meter.observe(s, k);
        EXPECT_EQ(st.contactVertices, model.vertexCount() - ((k % 2) ? 2 : 1));
        if (k >= 1) {
            EXPECT_EQ(st.motionSamples, model.vertexCount() - 2);
            EXPECT_EQ(st.rmsNormalMotionM, 0.0);
            EXPECT_EQ(st.peakNormalMotionM, 0.0);
        }
    }
    EXPECT_EQ(meter.summary().rmsNormalMotionM, 0.0);
    EXPECT_EQ(meter.summary().rmsPhiSecondDiffM, 0.0);
}

TEST(JitterMeter, ASaturatedNarrowBandIsNotContact)
{
    // A baked grid's values stop at its band (3 voxels: often under the contact distance, 2 x
    // thickness) with a zero gradient beyond it: a vertex out there is far from the solid,
    // whatever phi reads. Here a plane saturated at 7 mm; vertex 0 swings about 0.3-0.5 m up.
    struct SaturatedPlane final : public Sdf {
        float wsValue(const Vec3f& p) const override { return std::min(p.y, kSaturatedBand); }
        float wsValueAndGradient(const Vec3f& p, Vec3f* g) const override
        {
            *g = p.y < kSaturatedBand ? Vec3f{0.f, 1.f, 0.f} : Vec3f{};
            return wsValue(p);
        }
        BBox3f wsBounds() const override { return {{-1.f, -1.f, -1.f}, {1.f, kSaturatedBand, 1.f}}; }
        std::string describe() const override { return "plane saturated at 7 mm"; }
    };
    const ClothModel model = smallCloth();
    ColliderSettings cs;
    cs.detect.thickness = kThickness;
    const auto collider = makeColliderEffect(model, std::make_shared<SaturatedPlane>(), cs);
    JitterMeter meter(model.vertexCount(), *collider);
    ASSERT_GT(meter.summary().contactThresholdM, kSaturatedBand);
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 4; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = kThickness;
        s.x[0].y = (k % 2) ? 0.5f : 0.3f;
        const JitterStep& st = meter.observe(s, k);
        EXPECT_EQ(st.contactVertices, model.vertexCount() - 1);
        if (k >= 1) EXPECT_EQ(st.rmsNormalMotionM, 0.0);
    }
}

TEST(JitterMeter, SmoothSlidingOverASphereIsNotJitter)
{
    // One vertex circles a sphere at phi = thickness at constant angular speed: it moves a
    // lot per step, all of it tangential; phi's second difference is round-off.
    const float radius = 0.5f;
    RectangleSettings r;
    r.columns = r.rows = 2;
    ClothModel model = makeRectangleModel(r, 0.1f);
    ColliderSettings cs;
    cs.detect.thickness = kThickness;
    const auto collider = makeColliderEffect(model, std::make_shared<SphereSdf>(Vec3f{0, 0, 0}, radius), cs);
    JitterMeter meter(model.vertexCount(), *collider);
    ClothState s = makeRestState(model);
    const double w = 0.02; // rad per step
    const double rr = radius + kThickness;
    for (int k = 0; k <= 20; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            const double th = w * k + 0.3 * double(i);
            s.x[i] = {float(rr * std::sin(th)), float(rr * std::cos(th)), 0.f};
        }
        meter.observe(s, k);
    }
    const JitterSummary& sum = meter.summary();
    const double chord = 2 * rr * std::sin(w / 2);
    EXPECT_EQ(sum.motionSamples, 20u * model.vertexCount());
    EXPECT_NEAR(sum.meanTangentialMotionM, chord, 1e-6);
    // Tangential motion is 0.01 m per step; the normal and second-difference readings are
    // float round-off, four orders of magnitude below.
    EXPECT_LT(sum.rmsNormalMotionM, 1e-6);
    EXPECT_LT(sum.rmsPhiSecondDiffM, 1e-6);
}

TEST(JitterMeter, MovingColliderMotionIsSubtracted)
{
    // The ground rises at 0.1 m/s and the cloth rides on it: no motion relative to the surface.
    const ClothModel model = smallCloth();
    const auto collider =
        groundCollider(model, RigidTrack({RigidKey{0.0, {0, 0, 0}, {}}, RigidKey{1.0, {0, 0.1f, 0}, {}}}));
    JitterMeter meter(model.vertexCount(), *collider);
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 10; ++k) {
        s.time = 0.01 * k;
        for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = kThickness + 0.1f * float(s.time);
        const JitterStep& st = meter.observe(s, k);
        EXPECT_EQ(st.contactVertices, model.vertexCount());
        EXPECT_LT(st.peakNormalMotionM, 1e-6);
    }
    EXPECT_LT(meter.summary().rmsNormalMotionM, 1e-6);
    EXPECT_LT(meter.summary().rmsPhiSecondDiffM, 1e-6);
}

TEST(JitterMeter, WindowPenetrationAndCsv)
{
    const ClothModel model = smallCloth();
    const auto collider = groundCollider(model);
    JitterSettings js;
    js.startTimeS = 0.05;
    js.contactDistanceM = 0.f; // in contact only below the shell
    JitterMeter meter(model.vertexCount(), *collider, js);
    EXPECT_FLOAT_EQ(meter.contactThreshold(), kThickness);
    ClothState s = makeRestState(model);
    for (int k = 0; k <= 9; ++k) {
        s.time = 0.01 * k; // 0.05 arrives as a sum of steps in real runs: 5 * 0.01 here
        for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = 0.004f;
        // Big jumps before the window, none inside; one vertex 2 mm under the surface at k = 3.
        if (k < 5) s.x[2].y = (k % 2) ? 0.001f : 0.004f;
        if (k == 3) s.x[3].y = -0.002f;
        const JitterStep& st = meter.observe(s, k);
        EXPECT_EQ(st.inWindow, k >= 5);
    }
    const JitterSummary& w = meter.summary();
    EXPECT_EQ(w.steps, 5u);
    EXPECT_EQ(w.peakNormalMotionM, 0.0);          // the jumps were before the window
    EXPECT_FLOAT_EQ(w.maxPenetrationM, 0.f);      // so was the penetration
    EXPECT_NEAR(meter.steps()[3].maxPenetrationM, 0.002f, 1e-7f);
    EXPECT_GT(meter.steps()[3].peakNormalMotionM, 0.0);

    const std::string csv = meter.csv();
    EXPECT_EQ(csv.rfind(JitterMeter::csvHeader(), 0), 0u);
    // Frame 0: nothing to compare and no trace vertex -> empty fields.
    EXPECT_NE(csv.find("\n0,0,9,,,,,,,,,0\n"), std::string::npos) << csv;
    const std::string path = test::scratchDir("JitterCsv") + "/jitter.csv";
    meter.writeCsv(path);
    std::FILE* f = std::fopen(path.c_str(), "rb");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
}

TEST(JitterMeter, BadSettingsThrow)
{
    const ClothModel model = smallCloth();
    const auto collider = groundCollider(model);
    JitterSettings js;
    js.traceVertex = 9;
    EXPECT_THROW(JitterMeter(model.vertexCount(), *collider, js), ValueError);
    js = {};
    js.contactDistanceM = -1.f;
    EXPECT_THROW(JitterMeter(model.vertexCount(), *collider, js), ValueError);
    js = {};
    js.startTimeS = std::nan("");
    EXPECT_THROW(JitterMeter(model.vertexCount(), *collider, js), ValueError);
    JitterMeter meter(model.vertexCount(), *collider);
    ClothState wrong;
    wrong.x.resize(3);
    EXPECT_THROW(meter.observe(wrong, 0), ValueError);
}

TEST(JitterMeter, FromTheScenesMetricsBlock)
{
    SceneDesc scene = loadScene(test::sourceDir() + "/data/scenes/drag-plane.json");
    Simulation sim = buildSimulation(scene);
    EXPECT_TRUE(makeJitterMeter(scene, sim));
    scene.metrics.jitter->collider = 3;
    try {
        makeJitterMeter(scene, sim);
        FAIL() << "collider 3 accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("metrics.jitter.collider: collider 3 does not exist"), std::string::npos)
            << e.what();
    }
    scene.metrics.jitter->collider = 0;
    scene.metrics.jitter->vertex = 441;
    EXPECT_THROW(makeJitterMeter(scene, sim), ValueError);
    scene.metrics.jitter.reset();
    EXPECT_FALSE(makeJitterMeter(scene, sim)) << "no block: no meter";
}

namespace {

struct DragRun {
    JitterSummary summary;
    float colliderMaxPenetration = 0.f; // the collider's own (contact points, thickness - phi)
    double seconds = 0.0;
};

/// The shipped drag scene with every collider's response replaced, measured by its own
/// metrics.jitter block (vertex traced, window from its start).
DragRun runDrag(ContactResponse response, int frames)
{
    SceneDesc scene = loadScene(test::sourceDir() + "/data/scenes/drag-plane.json");
    for (ColliderDesc& c : scene.effects.colliders) c.settings.response = response;
    scene.frames = frames;
    Simulation sim = buildSimulation(scene);
    EXPECT_EQ(sim.colliders.size(), 1u);
    const std::unique_ptr<JitterMeter> jitter = makeJitterMeter(scene, sim);
    EXPECT_TRUE(jitter) << "drag-plane.json has a metrics.jitter block";
    if (!jitter) return {};
    JitterMeter& meter = *jitter;
    EXPECT_EQ(meter.settings().startTimeS, 0.5);
    EXPECT_EQ(meter.settings().traceVertex.value_or(0), 10u * 21u + 10u);
    meter.observe(sim.state, 0);
    DragRun run;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 1; k <= frames; ++k) {
        sim.solver->step(sim.state, sim.frameDt);
        meter.observe(sim.state, k);
        run.colliderMaxPenetration = std::max(run.colliderMaxPenetration, sim.colliders[0]->stats().maxPenetration);
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.summary = meter.summary();
    return run;
}

} // namespace

// method.md section 5: on the paper's drag scene, the proposed response (split) leaves contact
// vertices at least 100 times less normal motion than the "previous method" (velocity), with
// no more penetration and the same sliding.
TEST(JitterClaim, SplitRemovesTheVelocityResponsesJitterOnTheDragScene)
{
    const int frames = 120; // 1.2 s: settles by 0.5 s, then 0.7 s of dragging in the window
    const DragRun velocity = runDrag(ContactResponse::Velocity, frames);
    const DragRun split = runDrag(ContactResponse::Split, frames);
    const JitterSummary& v = velocity.summary;
    const JitterSummary& s = split.summary;
    std::printf("velocity: %s (%.2f s)\nsplit:    %s (%.2f s)\n", v.describe().c_str(), velocity.seconds,
                s.describe().c_str(), split.seconds);
    ASSERT_GT(s.motionSamples, 1000u);
    ASSERT_GT(v.motionSamples, 1000u);
    // The baseline really jitters (method.md: ~8e-5 m RMS per step).
    EXPECT_GT(v.rmsNormalMotionM, 1e-5);
    EXPECT_LE(s.rmsNormalMotionM * 100.0, v.rmsNormalMotionM);
    EXPECT_LE(s.rmsPhiSecondDiffM * 100.0, v.rmsPhiSecondDiffM);
    EXPECT_LE(s.maxPenetrationM, v.maxPenetrationM);
    EXPECT_LE(split.colliderMaxPenetration, velocity.colliderMaxPenetration + 1e-6f);
    EXPECT_NEAR(s.meanTangentialMotionM, v.meanTangentialMotionM, 0.1 * v.meanTangentialMotionM);
}
