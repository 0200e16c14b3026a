// Recovery from deep inside a grid collider (issue 7): a cloth that starts deeper inside a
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
#include <sdfcloth/sim/build.h>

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

SceneDesc scene(bool farField)
{
    const std::string json = R"({
      "version": 1, "frame_rate": 100, "substeps": 5,
      "cloth": { "rectangle": { "width": 0.2, "height": 0.2, "columns": 17, "rows": 17, "center": [0, 0.2, 0] } },
      "material": { "density": 0.1, "thickness": 0.005, "friction": 0.4 },
      "effects": {
        "stretch": {}, "shear": {}, "bending": {}, "damping": { "coefficient": 2 },
        "colliders": [ { "sdf": { "vdb": ")" + sphereVdb() + R"(" }, "far_field": )" +
                             (farField ? "true" : "false") + R"( } ]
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
    return r;
}

} // namespace

TEST(DeepInside, FarFieldPushesAClothOutOfAGridCollider)
{
    const SceneDesc sc = scene(true);
    ASSERT_TRUE(sc.effects.colliders.size() == 1);
    const Simulation probe = buildSimulation(sc);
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
    EXPECT_LE(r.recoveredAt, 10);         // out within 0.1 s
    EXPECT_GE(r.deepestEnd, -kThickness); // and still out at the end
}

// Open (see the report on issue 7): the far field gives every vertex its distance and an outward
// normal, and the collider projects the whole depth at once; on this sphere the vertices' normals
// diverge, the stiff cloth is stretched by half again in a few substeps, and that strain comes
// back as speed: measured 30 to 70 m/s after recovery (split, pbd; vertex or all contacts), the
// cloth leaving the sphere. A per-substep cap on the push (4 thicknesses) did not stop it. Run
// with --gtest_also_run_disabled_tests.
TEST(DeepInside, DISABLED_RecoveryDoesNotLaunchTheCloth)
{
    const RunResult r = run(scene(true), 150);
    ASSERT_GE(r.recoveredAt, 1);
    EXPECT_LT(r.maxSpeedAfter, 2.f);                       // a walking pace, for a 4 g cloth
    EXPECT_LT(r.maxKineticAfter, 0.5 * 0.004 * 1.0 * 1.0); // J: all of it at 1 m/s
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
