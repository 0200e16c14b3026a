// Where vertex contacts fail: coarse cloths (9 x 9 vertices over 1 m) falling
// onto a thin rod, a sharp box edge and a cone tip (data/scenes/hard-*.json). Each scene is run
// with contacts "vertex", "vertex+edge" and "vertex+edge+face", and after every frame the
// cloth's triangles are sampled densely against the exact analytic solid
// (sim/penetration.h): how deep the true surface reaches through the cloth.
//
// The bound: with vertex+edge+face, max true-surface penetration <= thickness + 0.5 voxel, where
// "voxel" is the scene's notional grid voxel, thickness / 2 = 2.5 mm, for the analytic collider,
// and the real voxel size for a VDB-baked variant of the same solid (the analytic SDF sampled
// into an OpenVDB narrow band, trilinear). Vertex contacts alone must exceed the bound: the
// scene is hard.
//
// The numbers are printed (and recorded as test properties) for docs/robustness.md, "Where vertex
// contacts fail": build/tests/sim/test_hard_contacts --gtest_filter='HardContacts.*'
#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/penetration.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/openvdb.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdfcloth;
namespace fs = std::filesystem;

namespace {

const char* const kHardScenes[] = {"hard-rod.json", "hard-box-edge.json", "hard-cone.json"};

SceneDesc loadHard(const std::string& name)
{
    return loadScene((fs::path(test::sourceDir()) / "data" / "scenes" / name).string());
}

/// The exact solid of an analytic scene collider (the test's reference surface).
SdfPtr analyticSdf(const ColliderShape& shape)
{
    if (const auto* c = std::get_if<CapsuleColliderDesc>(&shape)) return std::make_shared<CapsuleSdf>(c->aM, c->bM, c->radiusM);
    if (const auto* b = std::get_if<BoxColliderDesc>(&shape))
        return std::make_shared<BoxSdf>(b->centerM, b->halfExtentsM, b->roundingM);
    if (const auto* k = std::get_if<ConeColliderDesc>(&shape)) return std::make_shared<ConeSdf>(k->baseM, k->apexM, k->baseRadiusM);
    if (const auto* s = std::get_if<SphereColliderDesc>(&shape)) return std::make_shared<SphereSdf>(s->centerM, s->radiusM);
    ADD_FAILURE() << "not an analytic shape the hard scenes use";
    return nullptr;
}

/// The analytic solid sampled into an OpenVDB level set with voxel size `voxel` (m) and a narrow
/// band of `bandVoxels` voxels each side: voxel centres at index * voxel, so a VdbSdf reading it
/// interpolates exact distances. Only 8^3 blocks the band can reach are sampled (phi is
/// 1-Lipschitz).
openvdb::FloatGrid::Ptr sampleLevelSet(const Sdf& sdf, float voxel, float exteriorVoxels, float interiorVoxels = 3.f)
{
    return sampleSdfLevelSet(sdf, sdf.wsBounds(), voxel, double(exteriorVoxels) * voxel, double(interiorVoxels) * voxel);
}

struct RunResult {
    float maxPen = 0.f;       ///< m, max over frames of the dense max(0, -phi)
    float maxVertexPen = 0.f; ///< m, the same at vertices only
    float meanPen = 0.f;      ///< m, mean over frames of the dense mean
    double msPerFrame = 0.0;  ///< solver time only (not the measurement)
    float highest = 0.f;      ///< m, highest vertex y at the end
};

/// Runs `scene` for `frames` frames, measuring against `reference` after every frame.
RunResult run(const SceneDesc& scene, const Sdf& reference, int frames)
{
    Simulation sim = buildSimulation(scene);
    RunResult r;
    double seconds = 0.0, meanSum = 0.0;
    for (int f = 0; f < frames; ++f) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.solver->step(sim.state, sim.frameDt);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const PenetrationStats p = measurePenetration(reference, sim.solver->model(), sim.state, 16);
        r.maxPen = std::max(r.maxPen, p.maxPenetration);
        r.maxVertexPen = std::max(r.maxVertexPen, p.maxVertexPenetration);
        meanSum += p.meanPenetration;
    }
    r.meanPen = float(meanSum / frames);
    r.msPerFrame = 1e3 * seconds / frames;
    r.highest = -INFINITY;
    for (const Vec3f& x : sim.state.x) r.highest = std::max(r.highest, x.y);
    return r;
}

std::string mm(float m)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", 1e3 * m);
    return b;
}

/// The baked variant's exterior band, voxels: 36 x 2.5 mm = 9 cm, half a cell's diagonal
/// (17.7 cm), so that every edge and face whose search can reach the rod or the tip starts
/// inside the band. With sdfbake's default of 3 voxels the field is flat (+background, zero
/// gradient) at the corners and centroid where the closest-point search starts; the search then
/// restarts from a barycentric lattice (HardContacts.NarrowBandBakeStillCatchesThinSolids).
/// The wide band keeps this test about the contacts, not about that restart.
constexpr float kExteriorBandVoxels = 36.f;

constexpr int kFrames = 150; // 1.5 s: the fall, the catch (or not) and the drape

void hardScene(const char* name)
{
    const SceneDesc base = loadHard(name);
    ASSERT_FALSE(base.effects.colliders.empty());
    const ColliderDesc& collider = base.effects.colliders[0];
    const SdfPtr exact = analyticSdf(collider.shape);
    ASSERT_TRUE(exact);
    const float thickness = collider.settings.detect.thickness;
    const float notionalVoxel = thickness / 2.f;
    const float bound = thickness + 0.5f * notionalVoxel;

    // The VDB-baked variant of the same solid, at the notional voxel size.
    const std::string dir = test::scratchDir(std::string("HardContacts_") + name);
    const std::string vdbPath = (fs::path(dir) / "collider.vdb").string();
    writeVdb(vdbPath, {sampleLevelSet(*exact, notionalVoxel, kExteriorBandVoxels)});

    const ContactSet sets[] = {ContactSet::Vertex, ContactSet::VertexEdge, ContactSet::VertexEdgeFace};
    RunResult analytic[3], baked[3];
    for (int i = 0; i < 3; ++i) {
        SceneDesc s = base;
        s.effects.colliders[0].settings.detect.set = sets[i];
        analytic[i] = run(s, *exact, kFrames);
        s.effects.colliders[0].shape = VdbColliderDesc{vdbPath};
        baked[i] = run(s, *exact, kFrames);
    }
    std::ostringstream table;
    table << name << " (thickness " << mm(thickness) << " mm, voxel " << mm(notionalVoxel) << " mm, bound " << mm(bound)
          << " mm, " << kFrames << " frames)\n";
    for (int i = 0; i < 3; ++i) {
        for (int v = 0; v < 2; ++v) {
            const RunResult& r = v ? baked[i] : analytic[i];
            table << "  " << (v ? "vdb     " : "analytic") << " " << toString(sets[i]) << ": max " << mm(r.maxPen)
                  << " mm, vertices " << mm(r.maxVertexPen) << " mm, mean " << mm(r.meanPen) << " mm, "
                  << r.msPerFrame << " ms/frame, highest y " << r.highest << " m\n";
            const std::string key = std::string(v ? "vdb_" : "analytic_") + toString(sets[i]);
            ::testing::Test::RecordProperty(key + "_max_pen_mm", mm(r.maxPen));
            ::testing::Test::RecordProperty(key + "_ms_per_frame", std::to_string(r.msPerFrame));
        }
    }
    std::cout << table.str();

    // The full set keeps the true surface within the bound; vertices alone do not.
    EXPECT_LE(analytic[2].maxPen, bound) << table.str();
    EXPECT_LE(baked[2].maxPen, bound) << table.str();
    EXPECT_GT(analytic[0].maxPen, bound) << "the scene is not hard for vertex contacts\n" << table.str();
    EXPECT_GT(baked[0].maxPen, bound) << table.str();
    // Vertices alone never go below the surface: what gets through passes between them.
    EXPECT_LE(analytic[0].maxVertexPen, 0.5f * notionalVoxel) << table.str();
    // And the full set holds the cloth on the solid (rod, box top, cone tip: all at y = 0): the
    // rod lies 6.25 cm from the nearest row of vertices, so a cloth folded over it hangs them at
    // most that far below it; one that slipped off lies on the floor, 0.6 m down.
    EXPECT_GT(analytic[2].highest, -0.07f) << table.str();
    EXPECT_GT(baked[2].highest, -0.07f) << table.str();
}

} // namespace

TEST(HardContacts, ThinRod) { hardScene("hard-rod.json"); }
TEST(HardContacts, SharpBoxEdge) { hardScene("hard-box-edge.json"); }
TEST(HardContacts, ConeTip) { hardScene("hard-cone.json"); }

TEST(HardContacts, NarrowBandBakeStillCatchesThinSolids)
{
    // The same bake with sdfbake's default exterior band (3 voxels). The closest-point search
    // of an edge or face starts at its corners and centroid; where all of those are beyond the
    // band the field there is flat, and the search restarts from the lowest lattice point that
    // sees a gradient (contact/closest_point.h). Without that restart 9.4 mm (rod) and 51.6 mm
    // (cone) got through.
    for (const char* name : {"hard-rod.json", "hard-cone.json"}) {
        const SceneDesc base = loadHard(name);
        const SdfPtr exact = analyticSdf(base.effects.colliders[0].shape);
        const float voxel = base.effects.colliders[0].settings.detect.thickness / 2.f;
        const std::string vdbPath =
            (fs::path(test::scratchDir(std::string("HardContactsNarrow_") + name)) / "collider.vdb").string();
        writeVdb(vdbPath, {sampleLevelSet(*exact, voxel, 3.f)});
        SceneDesc s = base;
        s.effects.colliders[0].shape = VdbColliderDesc{vdbPath};
        const RunResult r = run(s, *exact, kFrames);
        std::cout << name << " vdb (3-voxel band) vertex+edge+face: max " << mm(r.maxPen) << " mm, highest y " << r.highest
                  << " m\n";
        ::testing::Test::RecordProperty(std::string(name) + "_narrow_band_max_pen_mm", mm(r.maxPen));
        const float thickness = base.effects.colliders[0].settings.detect.thickness;
        EXPECT_LE(r.maxPen, thickness + 0.5f * voxel) << name;
    }
}

TEST(HardContacts, WarmStartsHoldTheConeTipWithOneSearchIteration)
{
    // The cone tip under a face at 1 and 2 search iterations a detection: a cold search of 1
    // iteration stops short of the tip and lets it through (19.9 mm deep at the defaults; at 2
    // cold iterations it reached 5.6 mm, inside the bound); warm-started ones go on from the
    // last substep's point and hold it at both.
    const SceneDesc base = loadHard("hard-cone.json");
    const SdfPtr exact = analyticSdf(base.effects.colliders[0].shape);
    const float thickness = base.effects.colliders[0].settings.detect.thickness;
    const float bound = thickness + 0.25f * thickness; // as hardScene: thickness + half a notional voxel
    for (int iterations : {1, 2}) {
        RunResult r[2];
        for (int warm = 0; warm < 2; ++warm) {
            SceneDesc s = base;
            for (ColliderDesc& c : s.effects.colliders) {
                c.settings.detect.search.iterations = iterations;
                c.settings.detect.warmStart = warm != 0;
            }
            r[warm] = run(s, *exact, kFrames);
        }
        std::cout << "hard-cone, " << iterations << " search iteration(s): cold max " << mm(r[0].maxPen)
                  << " mm, warm max " << mm(r[1].maxPen) << " mm (bound " << mm(bound) << " mm)\n";
        ::testing::Test::RecordProperty("cone_i" + std::to_string(iterations) + "_cold_max_pen_mm", mm(r[0].maxPen));
        ::testing::Test::RecordProperty("cone_i" + std::to_string(iterations) + "_warm_max_pen_mm", mm(r[1].maxPen));
        if (iterations == 1) EXPECT_GT(r[0].maxPen, bound) << "a cold iteration should let the tip through";
        EXPECT_LE(r[1].maxPen, bound) << iterations;
        EXPECT_GT(r[1].highest, -0.05f) << iterations;
    }
}

// ---- determinism and boundedness over a long run --------------------------------------------

namespace {

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h)
{
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

struct LongRun {
    std::vector<std::uint64_t> frameHashes; ///< positions and velocities after each step
    std::vector<Vec3f> finalX;
    bool finite = true;
    BBox3f box;
    double initialEnergy = 0.0, maxEnergy = 0.0; ///< J, kinetic + gravitational (y from 0)
};

/// Kinetic plus gravitational energy, J (gravity along -y, potential 0 at y = 0).
double mechanicalEnergy(const ClothModel& m, const ClothState& s, float g)
{
    double e = 0.0;
    for (std::size_t i = 0; i < s.x.size(); ++i) e += double(m.mass[i]) * (0.5 * double(lengthSq(s.v[i])) + double(g) * s.x[i].y);
    return e;
}

LongRun runLong(const SceneDesc& scene, int steps, int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    Simulation sim = buildSimulation(scene);
    LongRun out;
    const float g = -scene.effects.gravity->accelerationMPerS2.y;
    out.initialEnergy = out.maxEnergy = mechanicalEnergy(sim.solver->model(), sim.state, g);
    out.frameHashes.reserve(std::size_t(steps));
    for (int i = 0; i < steps; ++i) {
        sim.solver->step(sim.state, sim.frameDt);
        out.maxEnergy = std::max(out.maxEnergy, mechanicalEnergy(sim.solver->model(), sim.state, g));
        std::uint64_t h = 1469598103934665603ull;
        h = fnv1a(sim.state.x.data(), sim.state.x.size() * sizeof(Vec3f), h);
        h = fnv1a(sim.state.v.data(), sim.state.v.size() * sizeof(Vec3f), h);
        out.frameHashes.push_back(h);
        for (const Vec3f& x : sim.state.x) {
            out.finite = out.finite && std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z);
            out.box.expand(x);
        }
    }
    out.finalX = sim.state.x;
    return out;
}

void longRun(const char* name, int steps)
{
    const SceneDesc scene = loadHard(name);
    const auto t0 = std::chrono::steady_clock::now();
    const LongRun one = runLong(scene, steps, 1);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << name << ": " << steps << " steps in " << seconds << " s at 1 thread; final box [" << one.box.min.x << ", "
              << one.box.min.y << ", " << one.box.min.z << "] - [" << one.box.max.x << ", " << one.box.max.y << ", "
              << one.box.max.z << "]\n";
    EXPECT_TRUE(one.finite) << name;
    // Bounded: the cloth (1 m, starting at rest) stays above the floor (its thickness shell
    // less round-off), within 1.5 m of the origin sideways and below start + 0.5 m (a side
    // swinging over the rod, the edge or the tip rises at most by the height it fell).
    const float floorY = std::get<PlaneColliderDesc>(scene.effects.colliders.back().shape).offsetM;
    EXPECT_GE(one.box.min.y, floorY - 1e-3f) << name;
    EXPECT_LE(one.box.max.y, scene.cloth.rectangle->center.y + 0.5f) << name;
    // Contacts, XPBD and friction only take energy out (no damping, no wind): kinetic plus
    // gravitational energy never exceeds its start (stored bending energy is >= 0).
    std::cout << name << ": energy " << one.initialEnergy << " J at rest, max " << one.maxEnergy << " J\n";
    EXPECT_LE(one.maxEnergy, one.initialEnergy + 1e-3 * std::fabs(one.initialEnergy) + 1e-6) << name;
    for (int a : {0, 2}) {
        EXPECT_GE(one.box.min[a], -1.5f) << name;
        EXPECT_LE(one.box.max[a], 1.5f) << name;
    }
    for (const int threads : {2, 8}) {
        const LongRun other = runLong(scene, steps, threads);
        ASSERT_EQ(other.finalX.size(), one.finalX.size());
        EXPECT_EQ(std::memcmp(other.finalX.data(), one.finalX.data(), one.finalX.size() * sizeof(Vec3f)), 0)
            << name << ": final positions differ at " << threads << " threads";
        std::size_t firstDiff = 0;
        while (firstDiff < one.frameHashes.size() && one.frameHashes[firstDiff] == other.frameHashes[firstDiff]) ++firstDiff;
        EXPECT_EQ(firstDiff, one.frameHashes.size()) << name << ": step " << firstDiff << " differs at " << threads << " threads";
    }
}

} // namespace

TEST(HardContactsLong, EveryHardSceneStaysFiniteBoundedAndBitwiseIdenticalFor2000Steps)
{
    for (const char* name : kHardScenes) {
        SCOPED_TRACE(name);
        longRun(name, 2000);
    }
}

TEST(HardContacts, EveryHardSceneIsBitwiseIdenticalAt1_2And8ThreadsFor200Steps)
{
    for (const char* name : kHardScenes) {
        SCOPED_TRACE(name);
        longRun(name, 200);
    }
}

TEST(Penetration, MeasuresTheTrueSurfaceInsideTrianglesAndIsDeterministic)
{
    // One triangle 1 cm above a plane, its centre pushed 2 mm into a sphere's top: the vertices
    // see nothing, the dense samples see the sphere.
    TriMesh tri;
    tri.positions = {{-1.f, 0.f, -1.f}, {1.f, 0.f, -1.f}, {0.f, 0.f, 1.f}};
    tri.triangles = {{0, 2, 1}};
    const ClothModel model = makeClothModel(tri, 0.1f);
    const ClothState state = makeRestState(model);
    const Vec3f centroid{0.f, 0.f, -1.f / 3.f};
    const SphereSdf ball(centroid - Vec3f{0.f, 0.1f - 0.002f, 0.f}, 0.1f);
    const PenetrationStats coarse = measurePenetration(ball, model, state, 1);
    EXPECT_EQ(coarse.maxPenetration, 0.f);
    EXPECT_EQ(coarse.samples, 3u);
    const PenetrationStats dense = measurePenetration(ball, model, state, 30); // the centroid is a sample
    EXPECT_EQ(dense.samples, 31u * 32u / 2u);
    EXPECT_NEAR(dense.maxPenetration, 0.002f, 1e-5f);
    EXPECT_EQ(dense.maxVertexPenetration, 0.f);
    EXPECT_GT(dense.meanPenetration, 0.f);
    EXPECT_LT(dense.meanPenetration, dense.maxPenetration);
    EXPECT_THROW(measurePenetration(ball, model, state, 0), ValueError);

    // A bigger cloth half inside a plane: the same bits at 1 and 8 threads.
    RectangleSettings r;
    r.columns = r.rows = 41;
    const ClothModel big = makeRectangleModel(r, 0.1f);
    ClothState s = makeRestState(big);
    for (std::size_t i = 0; i < s.x.size(); ++i) s.x[i].y = 0.01f * std::sin(float(i));
    const PlaneSdf floor({0.f, 1.f, 0.f}, 0.f);
    PenetrationStats at[2];
    for (int k = 0; k < 2; ++k) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, k ? 8u : 1u);
        at[k] = measurePenetration(floor, big, s, 8);
    }
    EXPECT_GT(at[0].maxPenetration, 0.009f);
    EXPECT_EQ(std::memcmp(&at[0].maxPenetration, &at[1].maxPenetration, sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(&at[0].meanPenetration, &at[1].meanPenetration, sizeof(float)), 0);
    EXPECT_EQ(at[0].maxVertexPenetration, at[1].maxVertexPenetration);
}
