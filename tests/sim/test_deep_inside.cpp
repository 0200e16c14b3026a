// Recovery from deep inside a grid collider: a cloth that starts deeper inside a
// narrow-band grid than the band sees phi = -background and no direction, and without a far
// field it stays there. With the far field (VdbSdfSettings::farField, scene key "far_field",
// on by default) every vertex gets a distance and an outward normal and is pushed out.
//
// The scene: a 0.2 m square cloth (17 x 17 vertices) 0.2 m inside a 0.5 m sphere sampled into a
// 3 + 3 voxel band at 1 cm (band 3 cm: the cloth starts 5.6 to 6.7 band-widths deep), no gravity,
// light damping. Measured against the exact sphere.
#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/scene/build.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

using namespace sdfcloth;
namespace fs = std::filesystem;

namespace {

constexpr float kRadius = 0.5f, kVoxel = 0.01f, kBand = 3 * kVoxel, kThickness = 0.005f;

const SphereSdf& exactSphere()
{
    static const SphereSdf s({0.f, 0.f, 0.f}, kRadius);
    return s;
}

/// The sphere's grid, written once per process.
const std::string& sphereVdb()
{
    static const std::string path = [] {
        initializeOpenVdb();
        const std::string p = (fs::path(test::scratchDir("DeepInside")) / "sphere.vdb").string();
        writeVdb(p, {sampleSdfLevelSet(exactSphere(), exactSphere().wsBounds(), kVoxel, kBand, kBand)});
        return p;
    }();
    return path;
}

/// `extra`: more keys for the collider (e.g. ", \"max_depenetration_speed\": 1e30").
SceneDesc scene(bool farField, const std::string& extra = "")
{
    const std::string json = R"({
      "version": 1, "frame_rate": 100, "substeps": 5,
      "cloth": { "rectangle": { "width": 0.2, "height": 0.2, "columns": 17, "rows": 17, "center": [0, 0.2, 0] } },
      "material": { "density": 0.1, "thickness": 0.005, "friction": 0.4 },
      "effects": {
        "stretch": {}, "shear": {}, "bending": {}, "damping": { "coefficient": 2 },
        "colliders": [ { "sdf": { "vdb": ")" + sphereVdb() + R"(" }, "far_field": )" +
                             (farField ? "true" : "false") + extra + R"( } ]
      }
    })";
    return parseScene(json, "", "deep-inside.json");
}

struct RunResult {
    int recoveredAt = -1;         ///< first frame after which every vertex has phi >= -thickness
    float deepestStart = 0.f;     ///< m, min exact phi at the start
    float deepestEnd = 0.f;       ///< m, min exact phi at the end
    double maxKineticAfter = 0.0; ///< J, max kinetic energy over the frames after recovery
    float maxSpeedAfter = 0.f;    ///< m/s, the fastest vertex over those frames
    float maxSpeedEnd = 0.f;      ///< m/s, the fastest vertex after the last frame
    double mass = 0.0;            ///< kg, the cloth's
    bool finite = true;
    std::vector<std::uint64_t> hashes; ///< x and v after each frame
};

float deepest(const ClothState& s)
{
    float m = INFINITY;
    for (const Vec3f& x : s.x) m = std::min(m, exactSphere().wsValue(x));
    return m;
}

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h)
{
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

RunResult run(const SceneDesc& sc, int frames)
{
    Simulation sim = buildSimulation(sc);
    const ClothModel& m = sim.solver->model();
    RunResult r;
    r.deepestStart = deepest(sim.state);
    for (int f = 0; f < frames; ++f) {
        sim.solver->step(sim.state, sim.frameDt);
        std::uint64_t h = 1469598103934665603ull;
        h = fnv1a(sim.state.x.data(), sim.state.x.size() * sizeof(Vec3f), h);
        h = fnv1a(sim.state.v.data(), sim.state.v.size() * sizeof(Vec3f), h);
        r.hashes.push_back(h);
        double ke = 0.0;
        for (std::size_t i = 0; i < sim.state.x.size(); ++i) {
            r.finite = r.finite && isFinite(sim.state.x[i]) && isFinite(sim.state.v[i]);
            ke += 0.5 * double(m.mass[i]) * double(lengthSq(sim.state.v[i]));
            if (r.recoveredAt >= 0) r.maxSpeedAfter = std::max(r.maxSpeedAfter, length(sim.state.v[i]));
        }
        if (r.recoveredAt >= 0) r.maxKineticAfter = std::max(r.maxKineticAfter, ke);
        const float d = deepest(sim.state);
        if (r.recoveredAt < 0 && d >= -kThickness) r.recoveredAt = f + 1;
    }
    r.deepestEnd = deepest(sim.state);
    for (std::size_t i = 0; i < sim.state.x.size(); ++i) {
        r.maxSpeedEnd = std::max(r.maxSpeedEnd, length(sim.state.v[i]));
        r.mass += double(m.mass[i]);
    }
    return r;
}

} // namespace

TEST(DeepInside, FarFieldPushesAClothOutOfAGridCollider)
{
    const SceneDesc sc = scene(true);
    ASSERT_TRUE(sc.effects.colliders.size() == 1);
    // The far field is built by the first query deeper than the band (the first substep's
    // detection here), not on load.
    Simulation probe = buildSimulation(sc);
    const std::string before = probe.colliders[0]->describe();
    EXPECT_NE(before.find("not built yet"), std::string::npos) << before;
    probe.solver->step(probe.state, probe.frameDt);
    const std::string what = probe.colliders[0]->describe();
    EXPECT_NE(what.find("far field voxel"), std::string::npos) << what;

    const int frames = 150;
    const RunResult r = run(sc, frames);
    std::cout << "far field on: deepest start " << r.deepestStart << " m, recovered after frame " << r.recoveredAt
              << ", deepest end " << r.deepestEnd << " m, after recovery max KE " << r.maxKineticAfter
              << " J, max speed " << r.maxSpeedAfter << " m/s\n";
    ::testing::Test::RecordProperty("recovered_after_frame", r.recoveredAt);
    ::testing::Test::RecordProperty("max_speed_after_m_per_s", std::to_string(r.maxSpeedAfter));
    ASSERT_LT(r.deepestStart, -3 * kBand); // 3+ band widths deep
    EXPECT_TRUE(r.finite);
    ASSERT_GE(r.recoveredAt, 1) << "still " << r.deepestEnd << " m inside after " << frames << " frames";
    // 0.3 m at the depenetration cap's 1 m/s (ColliderSettings::maxDepenetrationSpeed): 30 frames.
    EXPECT_LE(r.recoveredAt, 40);
    EXPECT_GE(r.deepestEnd, -kThickness); // and still out at the end
}

// The far field gives every vertex its distance and an outward normal. Pushed out the whole
// depth at once, each vertex along its own normal, the cloth was stretched ~2.5x (0.2 m from
// the centre to the 0.5 m surface), and that strain came back as speed: 43-72 m/s. (Moving the
// push into the previous position as well, so it is not velocity, did not help: measured the
// same 72 m/s, since the speed is the strain's.) The collider's depenetration cap
// (max_depenetration_speed, 1 m/s by default) lets a point that was deeper than the thickness
// inside since the substep's start move out at that speed at most, through the projection and the split response's
// landing alike; the rest waits for the next substeps, so the cloth comes out slowly enough
// for its constraints to keep up. Its kinetic energy after recovery is then at most that of
// the whole cloth moving at the cap speed. Without the cap (1e30 m/s) the launch is back:
// what the test would catch.
TEST(DeepInside, RecoveryDoesNotLaunchTheCloth)
{
    const float cap = 1.f; // m/s: ColliderSettings::maxDepenetrationSpeed's default
    const RunResult r = run(scene(true), 150);
    std::cout << "capped at " << cap << " m/s: recovered after frame " << r.recoveredAt << ", max KE after "
              << r.maxKineticAfter << " J (bound " << 0.5 * r.mass * cap * cap << "), max speed after "
              << r.maxSpeedAfter << " m/s, at the end " << r.maxSpeedEnd << " m/s\n";
    ASSERT_GE(r.recoveredAt, 1);
    EXPECT_LE(r.recoveredAt, 40); // 0.3 m at 1 m/s: measured 30
    EXPECT_GE(r.deepestEnd, -kThickness);
    EXPECT_LE(r.maxKineticAfter, 0.5 * r.mass * cap * cap); // measured 0.00083 of 0.002 J
    // No gravity brings it back: only the light damping slows it; measured 0.28 m/s 1.2 s on.
    EXPECT_LT(r.maxSpeedEnd, 0.5f * cap);

    const RunResult uncapped = run(scene(true, R"(, "max_depenetration_speed": 1e30)"), 20);
    std::cout << "uncapped: max speed after recovery " << uncapped.maxSpeedAfter << " m/s\n";
    EXPECT_GT(uncapped.maxSpeedAfter, 10.f * cap); // measured 43 m/s
}

TEST(DeepInside, TheDepenetrationCapLeavesLandingContactsAlone)
{
    // The paper's drag scene (a cloth resting on and dragged over a plane): every contact lands
    // from outside, the cap never acts, and every frame is bitwise the one without a cap.
    const SceneDesc capped = loadScene(test::shippedScene("drag-plane.json"));
    SceneDesc uncapped = capped;
    for (auto& c : uncapped.effects.colliders) c.settings.maxDepenetrationSpeed = INFINITY;
    Simulation a = buildSimulation(capped), b = buildSimulation(uncapped);
    for (int f = 0; f < 200; ++f) {
        a.solver->step(a.state, a.frameDt);
        b.solver->step(b.state, b.frameDt);
        ASSERT_EQ(0, std::memcmp(a.state.x.data(), b.state.x.data(), a.state.x.size() * sizeof(Vec3f))) << "frame " << f + 1;
        ASSERT_EQ(0, std::memcmp(a.state.v.data(), b.state.v.data(), a.state.v.size() * sizeof(Vec3f))) << "frame " << f + 1;
    }
    EXPECT_EQ(a.colliders[0]->stats().depenetrationCappedTotal, 0u);
    EXPECT_GT(a.colliders[0]->stats().detect.vertexContacts, 0u);
}

TEST(DeepInside, WithoutTheFarFieldTheClothStaysStuck)
{
    // What the far field fixes: no direction deeper than the band, so no contact, so nothing
    // moves the cloth (no gravity here): it ends exactly as deep as it started.
    const RunResult r = run(scene(false), 60);
    std::cout << "far field off: deepest start " << r.deepestStart << " m, end " << r.deepestEnd << " m\n";
    EXPECT_EQ(r.recoveredAt, -1);
    EXPECT_LT(r.deepestEnd, -3 * kBand);
    EXPECT_NEAR(r.deepestEnd, r.deepestStart, 1e-6f);
}

TEST(DeepInside, RecoveryIsBitwiseTheSameAtAnyThreadCount)
{
    const SceneDesc sc = scene(true);
    std::vector<std::uint64_t> ref;
    for (const int threads : {1, 2, 8}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        tbb::task_arena arena(threads);
        RunResult r;
        arena.execute([&] { r = run(sc, 40); });
        if (threads == 1) {
            ref = r.hashes;
            continue;
        }
        ASSERT_EQ(r.hashes.size(), ref.size());
        for (std::size_t f = 0; f < ref.size(); ++f) ASSERT_EQ(r.hashes[f], ref[f]) << threads << " threads, frame " << f + 1;
    }
}
