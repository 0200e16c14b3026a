// Scene files: every shipped scene parses to the values it says, defaults are filled in, an
// effect not named is absent, and every kind of bad input gives a typed error naming the file
// and the key path.
#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

using namespace sdfcloth;
namespace fs = std::filesystem;

namespace {

std::string scenesDir() { return (fs::path(test::sourceDir()) / "data" / "scenes").string(); }
std::string meshesDir() { return (fs::path(test::sourceDir()) / "data" / "meshes").string(); }
std::string scenePath(const std::string& name) { return (fs::path(scenesDir()) / name).string(); }

/// Parses `text` as "t.json" with relative paths resolving in data/meshes.
SceneDesc parse(const std::string& text) { return parseScene(text, meshesDir(), "t.json"); }

std::vector<std::uint32_t> range(std::uint32_t first, std::uint32_t count, std::uint32_t stride = 1)
{
    std::vector<std::uint32_t> v;
    for (std::uint32_t i = 0; i < count; ++i) v.push_back(first + i * stride);
    return v;
}

// ---- shipped scenes ---------------------------------------------------------------------

TEST(SceneShipped, EveryShippedSceneParses)
{
    int parsed = 0;
    for (const auto& entry : fs::directory_iterator(scenesDir())) {
        if (entry.path().extension() != ".json") continue;
        if (entry.path().filename() == "drape-box-vdb.json") continue; // needs the bake (below)
        SCOPED_TRACE(entry.path().string());
        const SceneDesc s = loadScene(entry.path().string());
        EXPECT_FALSE(s.description.empty()) << "shipped scenes say what they are";
        EXPECT_TRUE(s.cloth.rectangle.has_value() != s.cloth.mesh.has_value());
        EXPECT_TRUE(s.effects.gravity.has_value());
        EXPECT_FALSE(describeScene(s).empty());
        ++parsed;
    }
    EXPECT_GE(parsed, 5);
}

TEST(SceneShipped, DragPlaneIsThePapersScene)
{
    const SceneDesc s = loadScene(scenePath("drag-plane.json"));
    EXPECT_DOUBLE_EQ(s.frameDtS(), 0.01);
    EXPECT_EQ(s.substeps, 5);
    EXPECT_EQ(s.frames, 200);
    ASSERT_TRUE(s.cloth.rectangle);
    EXPECT_EQ(s.cloth.rectangle->rows, 21);
    EXPECT_EQ(s.cloth.rectangle->columns, 21);
    EXPECT_EQ(s.cloth.knownVertexCount(), 441u);
    ASSERT_EQ(s.effects.kinematicPins.size(), 1u);
    const auto& pin = s.effects.kinematicPins[0];
    EXPECT_EQ(pin.vertices, range(0, 21)); // grid row 0
    ASSERT_EQ(pin.keys.size(), 2u);
    const double speed = (pin.keys[1].translateM.x - pin.keys[0].translateM.x) / (pin.keys[1].timeS - pin.keys[0].timeS);
    EXPECT_NEAR(speed, 0.5, 1e-6);
    EXPECT_EQ(pin.keys[1].translateM.y, 0.f);
    ASSERT_EQ(s.effects.colliders.size(), 1u);
    const auto* plane = std::get_if<PlaneColliderDesc>(&s.effects.colliders[0].shape);
    ASSERT_NE(plane, nullptr);
    EXPECT_EQ(plane->normal, Vec3f(0, 1, 0));
    EXPECT_EQ(plane->offsetM, 0.f);
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.detect.thickness, 0.005f); // from material
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.staticFriction, 0.5f);  // from material
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.dynamicFriction, 0.5f); // from material
    EXPECT_TRUE(s.effects.pins.empty());
    EXPECT_FALSE(s.effects.wind);
    EXPECT_EQ(s.effects.gravity->accelerationMPerS2, Vec3f(0.f, -9.81f, 0.f));
}

TEST(SceneShipped, DescribeSceneListsOnlyTheBuiltEffects)
{
    const std::string d = describeScene(loadScene(scenePath("drag-plane.json")));
    EXPECT_NE(d.find("200 frames at 100 Hz (2 s), 5 substeps of 0.002 s"), std::string::npos) << d;
    EXPECT_NE(d.find("kinematic pin: 21 vertices"), std::string::npos) << d;
    EXPECT_NE(d.find("collider: plane normal [0, 1, 0], offset 0 m, thickness 0.005 m"), std::string::npos) << d;
    EXPECT_NE(d.find("gravity: [0, -9.81, 0] m/s^2"), std::string::npos) << d;
    EXPECT_EQ(d.find("wind"), std::string::npos) << d;
    EXPECT_EQ(d.find("damping"), std::string::npos) << d;
}

TEST(SceneShipped, FlagWindPinsAColumnAndBlows)
{
    const SceneDesc s = loadScene(scenePath("flag-wind.json"));
    ASSERT_TRUE(s.cloth.rectangle);
    ASSERT_EQ(s.effects.pins.size(), 1u);
    EXPECT_EQ(s.effects.pins[0].vertices, range(0, 21, 31)); // column 0 of 21 rows x 31 columns
    ASSERT_TRUE(s.effects.wind);
    EXPECT_EQ(s.effects.wind->velocityMPerS, Vec3f(8, 0, 1));
    EXPECT_FLOAT_EQ(s.effects.wind->lift, 0.3f);
    EXPECT_EQ(s.output.format, OutputFormat::Ply);
    EXPECT_EQ(s.material.bending, BendingModel::Isometric);
    ASSERT_TRUE(s.effects.bending);
    EXPECT_EQ(s.effects.bending->model, BendingModel::Isometric); // from material
    EXPECT_TRUE(s.effects.colliders.empty());
}

TEST(SceneShipped, HangPinsTwoTopCornersWithDefaults)
{
    const SceneDesc s = loadScene(scenePath("hang.json"));
    ASSERT_EQ(s.effects.pins.size(), 1u);
    EXPECT_EQ(s.effects.pins[0].vertices, (std::vector<std::uint32_t>{420, 440}));
    const MaterialDesc defaults;
    EXPECT_EQ(s.material.densityKgPerM2, defaults.densityKgPerM2);
    ASSERT_TRUE(s.effects.damping);
    EXPECT_EQ(s.effects.damping->coefficientPerS, defaults.dampingPerS);
    ASSERT_TRUE(s.effects.stretch);
    EXPECT_EQ(s.effects.stretch->compliance, defaults.stretchCompliance);
    EXPECT_EQ(s.output.format, OutputFormat::Obj);
    EXPECT_EQ(s.output.every, 1);
}

TEST(SceneShipped, DrapeSphereAndBoxColliders)
{
    const SceneDesc sphere = loadScene(scenePath("drape-sphere.json"));
    ASSERT_EQ(sphere.effects.colliders.size(), 2u);
    const auto* sp = std::get_if<SphereColliderDesc>(&sphere.effects.colliders[0].shape);
    ASSERT_NE(sp, nullptr);
    EXPECT_EQ(sp->centerM, Vec3f(0, 0.5f, 0));
    EXPECT_FLOAT_EQ(sp->radiusM, 0.3f);
    EXPECT_FLOAT_EQ(sphere.effects.damping->coefficientPerS, 0.1f);
    EXPECT_EQ(sphere.output.every, 2);

    const SceneDesc box = loadScene(scenePath("drape-box.json"));
    const auto* bx = std::get_if<BoxColliderDesc>(&box.effects.colliders[0].shape);
    ASSERT_NE(bx, nullptr);
    EXPECT_EQ(bx->halfExtentsM, Vec3f(0.4f, 0.3f, 0.2f));
    EXPECT_EQ(bx->roundingM, 0.f);
    const auto* floor = std::get_if<PlaneColliderDesc>(&box.effects.colliders[1].shape);
    ASSERT_NE(floor, nullptr);
    EXPECT_EQ(floor->normal, Vec3f(0, 1, 0)); // plane {} takes the defaults
}

TEST(SceneShipped, VdbSceneNamesTheMissingBake)
{
    // A copy in a folder of its own: the quick start bakes data/scenes/box.vdb beside the
    // original, and this must hold whatever that folder holds.
    const fs::path dir = test::scratchDir("SceneShipped.VdbSceneNamesTheMissingBake");
    fs::copy_file(scenePath("drape-box-vdb.json"), dir / "drape-box-vdb.json");
    try {
        loadScene((dir / "drape-box-vdb.json").string());
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("drape-box-vdb.json: effects.colliders[0].sdf.vdb: file not found"), std::string::npos) << msg;
        EXPECT_NE(msg.find("box.vdb"), std::string::npos) << msg;
    }
}

TEST(SceneShipped, VdbSceneParsesOnceBaked)
{
    const fs::path dir = test::scratchDir("SceneShipped.VdbSceneParsesOnceBaked");
    fs::copy_file(scenePath("drape-box-vdb.json"), dir / "drape-box-vdb.json");
    BakeSettings bs;
    bs.resolution = 24;
    const BakeResult bake = bakeMeshFile((fs::path(meshesDir()) / "box.obj").string(), bs);
    writeVdb((dir / "box.vdb").string(), {bake.grid});

    const SceneDesc s = loadScene((dir / "drape-box-vdb.json").string());
    ASSERT_EQ(s.effects.colliders.size(), 2u);
    const auto* vdb = std::get_if<VdbColliderDesc>(&s.effects.colliders[0].shape);
    ASSERT_NE(vdb, nullptr);
    EXPECT_TRUE(fs::equivalent(vdb->path, dir / "box.vdb")) << vdb->path;
    ASSERT_EQ(s.effects.colliders[0].motion.size(), 1u);
    EXPECT_EQ(s.effects.colliders[0].motion[0].translateM, Vec3f(0, 0.3f, 0));
}

// ---- defaults, optional effects, paths --------------------------------------------------

TEST(SceneParse, UnsetSubstepsKeepTheSubstepAtMostHalfAMillisecond)
{
    // The default follows the frame time (kDefaultSubstepS), so a 24 fps scene gets the same
    // substep as a 100 Hz one; a file's own count is kept, and a preset's fills an unset one.
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "frame_rate": 24})").substeps, 84);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "frame_rate": 30})").substeps, 67);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "frame_rate": 2000})").substeps, 1);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "frame_rate": 4000})").substeps, 1);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "frame_rate": 24, "substeps": 3})").substeps, 3);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "quality": "draft"})").substeps, 5);
    for (const double hz : {24.0, 25.0, 30.0, 48.0, 60.0, 100.0, 120.0, 333.0}) {
        const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "frame_rate": )" + std::to_string(hz) + "}");
        EXPECT_LE(s.substepDtS(), kDefaultSubstepS * (1 + 1e-9)) << hz;
        EXPECT_GT(s.substepDtS() * (1 + 1e-9), kDefaultSubstepS * double(s.substeps - 1) / double(s.substeps)) << hz;
    }
}

TEST(SceneParse, StretchAndShearIterationsDefaultAndRange)
{
    const SceneDesc d = parse(R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {}, "shear": {}}})");
    EXPECT_EQ(d.effects.stretch->iterations, kDefaultStretchIterations);
    EXPECT_EQ(d.effects.shear->iterations, kDefaultStretchIterations);
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {"iterations": 5}, "shear": {"iterations": 1}}})");
    EXPECT_EQ(s.effects.stretch->iterations, 5);
    EXPECT_EQ(s.effects.shear->iterations, 1);
    // Both solve by chains unless the scene names Gauss-Seidel.
    EXPECT_EQ(d.effects.stretch->solver, DistanceSolver::Chains);
    EXPECT_EQ(d.effects.shear->solver, DistanceSolver::Chains);
    const SceneDesc g = parse(R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {"solver": "gauss-seidel"}, "shear": {"solver": "gauss-seidel"}}})");
    EXPECT_EQ(g.effects.stretch->solver, DistanceSolver::GaussSeidel);
    EXPECT_EQ(g.effects.shear->solver, DistanceSolver::GaussSeidel);
    // The strain limit comes with stretch unless the scene turns it off or sets its own.
    ASSERT_TRUE(d.effects.stretch->strainLimit.has_value());
    EXPECT_EQ(*d.effects.stretch->strainLimit, kDefaultStrainLimit);
    EXPECT_FALSE(parse(R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {"strain_limit": false}}})")
                     .effects.stretch->strainLimit.has_value());
    EXPECT_EQ(*parse(R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {"strain_limit": 0.2}}})")
                   .effects.stretch->strainLimit,
              0.2f);
    // Tethers only where the scene names them ({} takes the default slack); false is absent.
    EXPECT_FALSE(d.effects.tethers.has_value());
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "effects": {"tethers": {}}})").effects.tethers->slack, 0.1f);
    EXPECT_FALSE(parse(R"({"cloth": {"rectangle": {}}, "effects": {"tethers": false}})").effects.tethers.has_value());
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "effects": {"tethers": {"slack": 0.25}}})").effects.tethers->slack, 0.25f);
    // The default bending model follows the cloth: flat rectangles isometric, meshes dihedral.
    EXPECT_EQ(d.material.bending, BendingModel::Isometric);
    EXPECT_EQ(parse(R"({"cloth": {"rectangle": {}}, "material": {"bending": "dihedral"}})").material.bending,
              BendingModel::Dihedral);
    for (const char* bad : {R"({"cloth": {"rectangle": {}}, "effects": {"stretch": {"iterations": 0}}})",
                            R"({"cloth": {"rectangle": {}}, "effects": {"shear": {"iterations": 101}}})"}) {
        try {
            parse(bad);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find("iterations"), std::string::npos) << e.what();
        }
    }
}

TEST(SceneParse, MinimalSceneHasEveryDefaultAndNoEffects)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}})");
    EXPECT_EQ(s.sourceName, "t.json");
    EXPECT_EQ(s.frameRateHz, 100.0);
    EXPECT_EQ(s.frames, 100);
    EXPECT_EQ(s.substeps, 20); // ceil(frame time / kDefaultSubstepS)
    EXPECT_DOUBLE_EQ(s.substepDtS(), 0.0005);
    EXPECT_DOUBLE_EQ(s.durationS(), 1.0);
    ASSERT_TRUE(s.cloth.rectangle);
    const RectangleSettings r;
    EXPECT_EQ(s.cloth.rectangle->rows, r.rows);
    EXPECT_EQ(s.cloth.rectangle->columns, r.columns);
    EXPECT_EQ(s.cloth.rectangle->center, r.center);
    EXPECT_EQ(s.cloth.rectangle->vAxis, r.vAxis);
    EXPECT_FALSE(s.cloth.mesh);
    EXPECT_EQ(s.material.thicknessM, MaterialDesc().thicknessM);
    const EffectsDesc& e = s.effects;
    EXPECT_FALSE(e.gravity || e.damping || e.wind || e.stretch || e.shear || e.bending);
    EXPECT_TRUE(e.pins.empty() && e.kinematicPins.empty() && e.colliders.empty());
    EXPECT_EQ(s.output.format, OutputFormat::Obj);
}

TEST(SceneParse, OnlyTheNamedEffectsArePresent)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"wind": {"velocity": [1, 2, 3]}}})");
    ASSERT_TRUE(s.effects.wind);
    EXPECT_FLOAT_EQ(s.effects.wind->drag, 1.f);
    EXPECT_FLOAT_EQ(s.effects.wind->airDensityKgPerM3, 1.2f);
    EXPECT_FALSE(s.effects.gravity);
    EXPECT_FALSE(s.effects.stretch);
    EXPECT_TRUE(s.effects.colliders.empty());
}

TEST(SceneParse, EffectValuesDefaultToTheMaterialAndOverrideIt)
{
    const SceneDesc s = parse(R"({
      "cloth": {"rectangle": {}},
      "material": {"stretch_compliance": 2e-7, "shear_compliance": 3e-6, "bend_compliance": 0.5,
                   "damping": 0.25, "thickness": 0.01, "friction": 0.7, "bending": "isometric"},
      "effects": {"stretch": {}, "shear": {"compliance": 1e-5}, "bending": {"model": "dihedral"},
                  "damping": {},
                  "colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "thickness": 0.02, "friction": 0}]}})");
    EXPECT_FLOAT_EQ(s.effects.stretch->compliance, 2e-7f);
    EXPECT_FLOAT_EQ(s.effects.shear->compliance, 1e-5f);
    EXPECT_FLOAT_EQ(s.effects.bending->compliance, 0.5f);
    EXPECT_EQ(s.effects.bending->model, BendingModel::Dihedral);
    EXPECT_FLOAT_EQ(s.effects.damping->coefficientPerS, 0.25f);
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.detect.thickness, 0.01f);
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.staticFriction, 0.7f);
    EXPECT_FLOAT_EQ(s.effects.colliders[0].settings.dynamicFriction, 0.7f);
    EXPECT_FLOAT_EQ(s.effects.colliders[1].settings.detect.thickness, 0.02f);
    EXPECT_FLOAT_EQ(s.effects.colliders[1].settings.staticFriction, 0.f);
    EXPECT_FLOAT_EQ(s.effects.colliders[1].settings.dynamicFriction, 0.f);
}

TEST(SceneParse, ColliderContactDefaultsAreTheLibrarys)
{
    // A collider naming nothing but its shape: the documented defaults, which are those of
    // ColliderSettings (thickness and friction come from the material instead).
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [{"sdf": {"plane": {}}}]}})");
    ASSERT_EQ(s.effects.colliders.size(), 1u);
    const ColliderDesc& c = s.effects.colliders[0];
    EXPECT_EQ(c.settings.detect.set, ContactSet::VertexEdgeFace);
    EXPECT_EQ(c.settings.response, ContactResponse::Split);
    EXPECT_EQ(c.settings.detect.search.optimizer, ContactOptimizer::ProjectedGradient);
    EXPECT_EQ(c.settings.detect.search.iterations, 20);
    EXPECT_FLOAT_EQ(c.settings.detect.search.stepSize, 1.f);
    EXPECT_FLOAT_EQ(c.settings.detect.search.tolerance, 1e-4f);
    EXPECT_TRUE(c.settings.detect.culling);
    EXPECT_EQ(c.settings.detect.margin, 0.f);
    EXPECT_EQ(c.settings.detect.maxContacts, 0u);
    EXPECT_FLOAT_EQ(c.settings.staticFriction, MaterialDesc().friction);
    EXPECT_FLOAT_EQ(c.settings.dynamicFriction, MaterialDesc().friction);
    EXPECT_FLOAT_EQ(c.settings.detect.thickness, MaterialDesc().thicknessM);

    const ClosestPointSettings search;
    EXPECT_EQ(c.settings.detect.search.optimizer, search.optimizer);
    EXPECT_EQ(c.settings.detect.search.iterations, search.iterations);
    EXPECT_EQ(c.settings.detect.search.stepSize, search.stepSize);
    EXPECT_EQ(c.settings.detect.search.tolerance, search.tolerance);
    const ContactDetectSettings detect;
    EXPECT_EQ(c.settings.detect.set, detect.set);
    EXPECT_EQ(c.settings.detect.culling, detect.culling);
    EXPECT_EQ(c.settings.detect.margin, detect.margin);
    EXPECT_EQ(c.settings.detect.maxContacts, detect.maxContacts);
    // An empty search object is the same as none.
    const SceneDesc e = parse(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [{"sdf": {"plane": {}}, "search": {}}]}})");
    EXPECT_EQ(e.effects.colliders[0].settings.detect.search.iterations, 20);
    EXPECT_TRUE(e.effects.colliders[0].settings.detect.culling);
}

TEST(SceneParse, ColliderContactKeys)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "material": {"friction": 0.2},
      "effects": {"colliders": [
        {"sdf": {"plane": {}}, "contacts": "vertex", "response": "pbd", "friction": 0.6, "dynamic_friction": 0.4,
         "margin": 0.002, "max_contacts": 1000,
         "search": {"optimizer": "frank-wolfe", "iterations": 0, "step_size": 0.5, "tolerance": 0, "culling": false,
                    "warm_start": false}},
        {"sdf": {"plane": {}}, "contacts": "vertex+edge", "response": "velocity", "static_friction": 0.1},
        {"sdf": {"plane": {}}, "contacts": "vertex+edge+face", "response": "split", "dynamic_friction": 0.9,
         "friction": 0.5, "search": {"iterations": 10000, "reuse": false}}]}})");
    const auto& c = s.effects.colliders;
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[0].settings.detect.set, ContactSet::Vertex);
    EXPECT_EQ(c[0].settings.response, ContactResponse::Pbd);
    EXPECT_FLOAT_EQ(c[0].settings.staticFriction, 0.6f); // "friction"
    EXPECT_FLOAT_EQ(c[0].settings.dynamicFriction, 0.4f); // overridden
    EXPECT_FLOAT_EQ(c[0].settings.detect.margin, 0.002f);
    EXPECT_EQ(c[0].settings.detect.maxContacts, 1000u);
    EXPECT_EQ(c[0].settings.detect.search.optimizer, ContactOptimizer::FrankWolfe);
    EXPECT_EQ(c[0].settings.detect.search.iterations, 0);
    EXPECT_FLOAT_EQ(c[0].settings.detect.search.stepSize, 0.5f);
    EXPECT_FALSE(c[0].settings.detect.warmStart);
    EXPECT_TRUE(c[1].settings.detect.warmStart); // the default
    EXPECT_TRUE(c[1].settings.detect.reuseSearches); // the default
    EXPECT_FALSE(c[2].settings.detect.reuseSearches);
    EXPECT_EQ(c[0].settings.detect.search.tolerance, 0.f);
    EXPECT_FALSE(c[0].settings.detect.culling);

    EXPECT_EQ(c[1].settings.detect.set, ContactSet::VertexEdge);
    EXPECT_EQ(c[1].settings.response, ContactResponse::Velocity);
    EXPECT_FLOAT_EQ(c[1].settings.staticFriction, 0.1f);
    EXPECT_FLOAT_EQ(c[1].settings.dynamicFriction, 0.2f); // material.friction
    EXPECT_EQ(c[1].settings.detect.search.iterations, 20);

    // The specific key wins over "friction" whatever the order in the file, and dynamic may
    // exceed static.
    EXPECT_EQ(c[2].settings.detect.set, ContactSet::VertexEdgeFace);
    EXPECT_EQ(c[2].settings.response, ContactResponse::Split);
    EXPECT_FLOAT_EQ(c[2].settings.staticFriction, 0.5f);
    EXPECT_FLOAT_EQ(c[2].settings.dynamicFriction, 0.9f);
    EXPECT_EQ(c[2].settings.detect.search.iterations, 10000);
    EXPECT_EQ(c[2].settings.detect.search.optimizer, ContactOptimizer::ProjectedGradient);

    const std::string d = describeScene(s);
    EXPECT_NE(d.find("friction static 0.6 / dynamic 0.4, contacts vertex, response pbd, margin 0.002 m, max contacts 1000"),
              std::string::npos) << d;
    EXPECT_NE(d.find("contacts vertex+edge, response velocity, search pgd (20 iterations, step 1, tolerance 0.0001, "
                     "culling on, warm start on, reuse on), margin 0 m, max contacts unlimited"),
              std::string::npos) << d;
    EXPECT_NE(d.find("contacts vertex+edge+face, response split, search pgd (10000 iterations"), std::string::npos) << d;
}

TEST(SceneParse, EveryColliderShapeAndMotion)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
      {"sdf": {"capsule": {"a": [0, 0, 0], "b": [1, 0, 0], "radius": 0.1}},
       "motion": {"keys": [{"time": 0}, {"time": 1.5, "translate": [0, 1, 0], "rotate_deg": [0, 90, 0]}],
                  "pivot": [0.5, 0, 0], "interpolation": "catmull-rom", "rotation": "euler"}},
      {"sdf": {"torus": {"center": [0, 1, 0], "major_radius": 0.5, "minor_radius": 0.1}}},
      {"sdf": {"box": {"half_extents": [1, 2, 3], "rounding": 0.5}}}]}})");
    const auto& c = s.effects.colliders;
    ASSERT_EQ(c.size(), 3u);
    const auto* cap = std::get_if<CapsuleColliderDesc>(&c[0].shape);
    ASSERT_NE(cap, nullptr);
    EXPECT_EQ(cap->bM, Vec3f(1, 0, 0));
    ASSERT_EQ(c[0].motion.size(), 2u);
    EXPECT_EQ(c[0].motion[0].translateM, Vec3f());
    EXPECT_EQ(c[0].motion[1].rotateDeg, Vec3f(0, 90, 0));
    EXPECT_DOUBLE_EQ(c[0].motion[1].timeS, 1.5);
    EXPECT_EQ(c[0].motionSettings.pivot, Vec3f(0.5f, 0, 0));
    EXPECT_EQ(c[0].motionSettings.interpolation, KeyInterpolation::CatmullRom);
    EXPECT_EQ(c[0].motionSettings.rotation, RotationInterpolation::Euler);
    EXPECT_EQ(c[1].motionSettings.interpolation, KeyInterpolation::Linear); // the defaults
    EXPECT_EQ(c[1].motionSettings.rotation, RotationInterpolation::Slerp);
    const auto* tor = std::get_if<TorusColliderDesc>(&c[1].shape);
    ASSERT_NE(tor, nullptr);
    EXPECT_FLOAT_EQ(tor->minorRadiusM, 0.1f);
    EXPECT_FLOAT_EQ(std::get<BoxColliderDesc>(c[2].shape).roundingM, 0.5f);
    EXPECT_TRUE(c[1].motion.empty());
}

TEST(SceneParse, ConeColliderAndElementSlack)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
      {"sdf": {"cone": {"base": [0, -0.5, 0], "apex": [0.1, 0, -0.2], "base_radius": 0.15}}, "element_slack": 0.25},
      {"sdf": {"plane": {}}, "element_slack": 0},
      {"sdf": {"plane": {}}, "contacts": "vertex"}]}})");
    const auto& c = s.effects.colliders;
    ASSERT_EQ(c.size(), 3u);
    const auto* cone = std::get_if<ConeColliderDesc>(&c[0].shape);
    ASSERT_NE(cone, nullptr);
    EXPECT_EQ(cone->baseM, Vec3f(0, -0.5f, 0));
    EXPECT_EQ(cone->apexM, Vec3f(0.1f, 0, -0.2f));
    EXPECT_FLOAT_EQ(cone->baseRadiusM, 0.15f);
    EXPECT_FLOAT_EQ(c[0].settings.detect.elementSlack, 0.25f);
    EXPECT_EQ(c[1].settings.detect.elementSlack, 0.f);
    // The default is the library's.
    EXPECT_EQ(c[2].settings.detect.elementSlack, ContactDetectSettings().elementSlack);
    EXPECT_FLOAT_EQ(c[2].settings.detect.elementSlack, 0.1f);
    // The build carries it, and the cone is a ConeSdf.
    const Simulation sim = buildSimulation(s);
    ASSERT_EQ(sim.colliders.size(), 3u);
    EXPECT_EQ(sim.colliders[0]->settings().label, "cone");
    EXPECT_EQ(sim.colliders[0]->settings().detect.elementSlack, 0.25f);
    EXPECT_EQ(sim.colliders[0]->sdf().describe().rfind("cone", 0), 0u) << sim.colliders[0]->sdf().describe();
    EXPECT_NEAR(sim.colliders[0]->sdf().wsValue({0.1f, 0.01f, -0.2f}), 0.01f, 1e-5f); // 1 cm above the apex

    const std::string d = describeScene(s);
    EXPECT_NE(d.find("collider: cone base [0, -0.5, 0] m, apex [0.1, 0, -0.2] m, base radius 0.15 m"), std::string::npos) << d;
    EXPECT_NE(d.find("max contacts unlimited, element slack 0.25\n"), std::string::npos) << d;
    EXPECT_NE(d.find("max contacts unlimited, element slack 0\n"), std::string::npos) << d;
    // Vertex contacts have no element contacts to slacken: not printed.
    EXPECT_NE(d.find("contacts vertex, response split, margin 0 m, max contacts unlimited\n"), std::string::npos) << d;
}

TEST(SceneParse, MaxDepenetrationSpeed)
{
    const SceneDesc s = parse(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
      {"sdf": {"plane": {}}, "max_depenetration_speed": 2.5}, {"sdf": {"plane": {}}}]}})");
    const auto& c = s.effects.colliders;
    ASSERT_EQ(c.size(), 2u);
    EXPECT_FLOAT_EQ(c[0].settings.maxDepenetrationSpeed, 2.5f);
    EXPECT_EQ(c[1].settings.maxDepenetrationSpeed, ColliderSettings().maxDepenetrationSpeed); // the library's default
    const Simulation sim = buildSimulation(s);
    EXPECT_FLOAT_EQ(sim.colliders[0]->settings().maxDepenetrationSpeed, 2.5f);
    const std::string d = describeScene(s);
    EXPECT_NE(d.find(", max depenetration speed 2.5 m/s"), std::string::npos) << d; // printed when not the default
    EXPECT_EQ(d.find("max depenetration speed 1 m/s"), std::string::npos) << d;
}

TEST(SceneShipped, HardScenesAreCoarseClothsOverThinAnalyticSolids)
{
    for (const char* name : {"hard-rod.json", "hard-box-edge.json", "hard-cone.json"}) {
        SCOPED_TRACE(name);
        const SceneDesc s = loadScene(scenePath(name));
        ASSERT_TRUE(s.cloth.rectangle);
        EXPECT_LE(s.cloth.rectangle->columns, 11);
        EXPECT_LE(s.cloth.rectangle->rows, 11);
        ASSERT_EQ(s.effects.colliders.size(), 2u); // the hard solid, then a floor
        const ColliderDesc& c = s.effects.colliders[0];
        EXPECT_EQ(c.settings.detect.set, ContactSet::VertexEdgeFace);
        EXPECT_EQ(c.settings.response, ContactResponse::Split);
        EXPECT_FLOAT_EQ(c.settings.detect.elementSlack, 0.1f);
        EXPECT_NE(s.description.find("Where vertex contacts fail"), std::string::npos);
        EXPECT_TRUE(std::holds_alternative<PlaneColliderDesc>(s.effects.colliders[1].shape));
    }
    EXPECT_FLOAT_EQ(std::get<CapsuleColliderDesc>(loadScene(scenePath("hard-rod.json")).effects.colliders[0].shape).radiusM, 0.01f);
    EXPECT_EQ(std::get<BoxColliderDesc>(loadScene(scenePath("hard-box-edge.json")).effects.colliders[0].shape).roundingM, 0.f);
    EXPECT_TRUE(std::holds_alternative<ConeColliderDesc>(loadScene(scenePath("hard-cone.json")).effects.colliders[0].shape));
}

TEST(SceneParse, MetricsJitterBlock)
{
    const std::string kRectangle = R"("cloth": {"rectangle": {}})"; // 21 x 21
    const std::string colliders = R"("effects": {"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"sphere": {"radius": 1}}}]})";
    EXPECT_FALSE(parse("{" + kRectangle + ", " + colliders + "}").metrics.jitter) << "absent: not measured";
    const SceneDesc a = parse("{" + kRectangle + ", " + colliders + R"(, "metrics": {"jitter": {"vertex": 7}}})");
    ASSERT_TRUE(a.metrics.jitter);
    EXPECT_EQ(a.metrics.jitter->collider, 0u);
    EXPECT_EQ(a.metrics.jitter->vertex, 7u);
    EXPECT_EQ(a.metrics.jitter->startS, 0.0);
    EXPECT_FALSE(a.metrics.jitter->contactDistanceM);
    const SceneDesc b = parse("{" + kRectangle + ", " + colliders +
                              R"(, "metrics": {"jitter": {"collider": 1, "vertex": {"grid_row": 2, "grid_column": 3},
                                  "start": 0.25, "contact_distance": 0.002}}})");
    ASSERT_TRUE(b.metrics.jitter);
    EXPECT_EQ(b.metrics.jitter->collider, 1u);
    EXPECT_EQ(b.metrics.jitter->vertex, 2u * 21u + 3u);
    EXPECT_EQ(b.metrics.jitter->startS, 0.25);
    EXPECT_FLOAT_EQ(b.metrics.jitter->contactDistanceM.value_or(-1.f), 0.002f);
    EXPECT_NE(describeScene(b).find("metrics: jitter against collider 1, traced vertex 45"), std::string::npos)
        << describeScene(b);
}

TEST(SceneShipped, PaperScenesMeasureJitter)
{
    for (const char* name : {"drag-plane.json", "drape-sphere.json", "drape-box.json"}) {
        const SceneDesc s = loadScene(scenePath(name));
        ASSERT_TRUE(s.metrics.jitter) << name;
        EXPECT_EQ(s.metrics.jitter->collider, 0u) << name;
        const auto& r = *s.cloth.rectangle;
        EXPECT_EQ(s.metrics.jitter->vertex, std::uint32_t((r.rows / 2) * r.columns + r.columns / 2)) << name << ": the middle";
        EXPECT_GT(s.metrics.jitter->startS, 0.0) << name << ": the window starts after the cloth settles";
    }
}

TEST(SceneParse, MeshClothResolvesAgainstTheBaseDir)
{
    const SceneDesc s = parse(R"({"cloth": {"mesh": {"path": "box.obj", "transform": {"translate": [0, 1, 0], "scale": 2}}},
                                  "effects": {"pins": [{"vertices": [0, 5]}]}})");
    ASSERT_TRUE(s.cloth.mesh);
    EXPECT_TRUE(fs::equivalent(s.cloth.mesh->path, fs::path(meshesDir()) / "box.obj"));
    EXPECT_EQ(s.cloth.mesh->translate, Vec3f(0, 1, 0));
    EXPECT_EQ(s.cloth.mesh->scale, 2.f);
    EXPECT_EQ(s.cloth.knownVertexCount(), 0u);
    EXPECT_EQ(s.effects.pins[0].vertices, (std::vector<std::uint32_t>{0, 5}));

    // An absolute path ignores the base folder.
    const std::string abs = (fs::path(meshesDir()) / "box.obj").string();
    const SceneDesc a = parseScene(R"({"cloth": {"mesh": {"path": ")" + abs + R"("}}})", "/nonexistent", "a.json");
    EXPECT_TRUE(fs::equivalent(a.cloth.mesh->path, abs));
}

TEST(SceneParse, LoadSceneResolvesAgainstTheSceneFolder)
{
    const fs::path dir = test::scratchDir("SceneParse.LoadSceneResolvesAgainstTheSceneFolder");
    fs::create_directories(dir / "sub");
    fs::copy_file(fs::path(meshesDir()) / "box.obj", dir / "sub" / "cloth.obj");
    std::ofstream(dir / "s.json") << R"({"cloth": {"mesh": {"path": "sub/cloth.obj"}}})";
    const SceneDesc s = loadScene((dir / "s.json").string());
    EXPECT_TRUE(fs::equivalent(s.cloth.mesh->path, dir / "sub" / "cloth.obj"));
    fs::remove(dir / "sub" / "cloth.obj");
    EXPECT_THROW(loadScene((dir / "s.json").string()), IoError);
}

TEST(SceneParse, MissingSceneFileIsAnIoError)
{
    EXPECT_THROW(loadScene("/nonexistent/scene.json"), IoError);
}

TEST(SceneParse, OversizedInputIsRefused)
{
    const std::string big = R"({"cloth": {"rectangle": {}}, "description": ")" + std::string(kSceneMaxFileBytes, 'x') + "\"}";
    try {
        parse(big);
        FAIL() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("t.json: "), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("limit"), std::string::npos) << e.what();
    }
}

TEST(SceneParse, NestingUpToTheLimitIsAccepted)
{
    // 1 (root) + 62 arrays = 63 levels, under the limit of 64 (the error cases test 65+).
    std::string deep = std::string(62, '[') + std::string(62, ']');
    EXPECT_THROW(parse(R"({"cloth": {"rectangle": {}}, "description": )" + deep + "}"), FormatError)
        << "accepted by the depth check, rejected as a non-string description";
    try {
        parse(R"({"cloth": {"rectangle": {}}, "description": )" + deep + "}");
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("description: must be a string"), std::string::npos) << e.what();
    }
}

// ---- bad input: one table, each case with its exception type and message ------------------

enum class Kind { Format, Value, Io };

struct BadCase {
    const char* name;
    std::string text;
    Kind kind;
    std::string message; ///< must appear after "t.json: "
};

std::ostream& operator<<(std::ostream& o, const BadCase& c) { return o << c.name; }

const std::string kRect = R"("cloth": {"rectangle": {}})";
std::string withEffects(const std::string& effects) { return "{" + kRect + R"(, "effects": )" + effects + "}"; }

const std::vector<BadCase> kBadCases = {
    {"UnknownTopLevelKey", "{" + kRect + R"(, "fps": 30})", Kind::Format, "fps: unknown key (allowed here: version, description"},
    {"UnknownNestedKey", R"({"cloth": {"rectangle": {"colums": 3}}})", Kind::Format, "cloth.rectangle.colums: unknown key"},
    {"UnknownEffect", withEffects(R"({"magnetism": {}})"), Kind::Format, "effects.magnetism: unknown key"},
    {"UnknownShape", withEffects(R"({"colliders": [{"sdf": {"pyramid": {}}}]})"), Kind::Format,
     "effects.colliders[0].sdf.pyramid: unknown key (allowed here: vdb, plane, sphere, box, capsule, torus, cone, union, sample)"},
    {"WrongTypeString", "{" + kRect + R"(, "frames": "100"})", Kind::Format, "frames: must be an integer, got a string"},
    {"WrongTypeBool", "{" + kRect + R"(, "material": {"friction": true}})", Kind::Format, "material.friction: must be a number, got a boolean"},
    {"WrongTypeNull", R"({"cloth": {"rectangle": {"width": null}}})", Kind::Format, "cloth.rectangle.width: must be a number, got null"},
    {"NegativeColliderThickness", withEffects(R"({"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "thickness": -0.01}]})"),
     Kind::Value, "effects.colliders[1].thickness: must be >= 0, got -0.01"},
    {"NegativeFriction", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "friction": -5, "static_friction": 0.3, "dynamic_friction": 0.3}]})"),
     Kind::Value, "effects.colliders[0].friction: must be >= 0, got -5"},
    {"ZeroSearchStep", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"step_size": 0}}]})"),
     Kind::Value, "effects.colliders[0].search.step_size: must be > 0, got 0"},
    {"NegativeStartFrame", "{" + kRect + R"(, "output": {"start_frame": -1}})", Kind::Value,
     "output.start_frame: must be in [0, 10000000], got -1"},
    {"ZeroTetherSlack", withEffects(R"({"tethers": {"slack": 0}})"), Kind::Value, "effects.tethers.slack: must be > 0, got 0"},
    {"TethersTrue", withEffects(R"({"tethers": true})"), Kind::Format,
     "effects.tethers: must be an object ({} or {\"slack\": 0.1}) or false, got a boolean"},
    {"UnknownTetherKey", withEffects(R"({"tethers": {"stiffness": 1}})"), Kind::Format, "effects.tethers.stiffness: unknown key"},
    {"ZeroStrainLimit", withEffects(R"({"stretch": {"strain_limit": 0}})"), Kind::Value,
     "effects.stretch.strain_limit: must be > 0, got 0"},
    {"PercentStrainLimit", withEffects(R"({"stretch": {"strain_limit": 15}})"), Kind::Value,
     "effects.stretch.strain_limit: must be <= 10 (a fraction: 0.08 is 8 %), got 15"},
    {"UnknownStretchSolver", withEffects(R"({"stretch": {"solver": "jacobi"}})"), Kind::Value,
     "effects.stretch.solver: unknown value \"jacobi\" (expected one of \"chains\", \"gauss-seidel\")"},
    {"StretchSolverNumber", withEffects(R"({"shear": {"solver": 1}})"), Kind::Format, "effects.shear.solver: must be a string"},
    {"StrainLimitTrue", withEffects(R"({"stretch": {"strain_limit": true}})"), Kind::Format,
     "effects.stretch.strain_limit: must be a number (the largest strain, e.g. 0.08) or false, got a boolean"},
    {"ZeroDensity", "{" + kRect + R"(, "material": {"density": 0}})", Kind::Value, "material.density: must be > 0, got 0"},
    {"NegativeCompliance", "{" + kRect + R"(, "material": {"bend_compliance": -1}})", Kind::Value, "material.bend_compliance: must be >= 0"},
    {"OverflowToInfinity", "{" + kRect + ",\n" + R"("frame_rate": 1e999})", Kind::Format, "line 2, column 15: number overflow parsing '1e999'"},
    {"OverflowToMinusInfinity", R"({"cloth": {"rectangle": {"center": [0, -1e400, 0]}}})", Kind::Format, "line 1, column 40: number overflow parsing '-1e400' (numbers must be finite)"},
    {"OutOfFloatRange", R"({"cloth": {"rectangle": {"width": 1e300}}})", Kind::Value, "cloth.rectangle.width: out of the range of a 32-bit float"},
    {"RowsOne", R"({"cloth": {"rectangle": {"rows": 1}}})", Kind::Value, "cloth.rectangle.rows: must be in [2, 4096], got 1"},
    {"RowsFraction", R"({"cloth": {"rectangle": {"rows": 2.5}}})", Kind::Format, "cloth.rectangle.rows: must be an integer, got the number 2.5"},
    {"RowsFloatLiteral", R"({"cloth": {"rectangle": {"columns": 3.0}}})", Kind::Format, "cloth.rectangle.columns: must be an integer"},
    {"RowsHuge", R"({"cloth": {"rectangle": {"rows": 18446744073709551615}}})", Kind::Value, "cloth.rectangle.rows: must be in [2, 4096], got 18446744073709551615"},
    {"TooManyGridVertices", R"({"cloth": {"rectangle": {"rows": 4096, "columns": 4096}}})", Kind::Value, "cloth.rectangle: rows x columns = 16777216"},
    {"ParallelAxes", R"({"cloth": {"rectangle": {"u_axis": [1, 0, 0], "v_axis": [-2, 0, 0]}}})", Kind::Value, "cloth.rectangle.v_axis: must not be parallel"},
    {"ZeroAxis", R"({"cloth": {"rectangle": {"u_axis": [0, 0, 0]}}})", Kind::Value, "cloth.rectangle.u_axis: must be a non-zero"},
    {"BothRectangleAndMesh", R"({"cloth": {"rectangle": {}, "mesh": {"path": "box.obj"}}})", Kind::Value, "cloth: give exactly one of \"rectangle\" and \"mesh\""},
    {"NeitherRectangleNorMesh", R"({"cloth": {}})", Kind::Format, "cloth: missing \"rectangle\" or \"mesh\""},
    {"MissingCloth", R"({"frames": 10})", Kind::Format, "cloth: missing required key"},
    {"MissingMeshFile", R"({"cloth": {"mesh": {"path": "no-such-cloth.obj"}}})", Kind::Io, "cloth.mesh.path: file not found: "},
    {"MeshPathIsAFolder", R"({"cloth": {"mesh": {"path": "."}}})", Kind::Io, "cloth.mesh.path: file not found: "},
    {"MissingVdbFile", withEffects(R"({"colliders": [{"sdf": {"vdb": "missing.vdb"}}]})"), Kind::Io, "effects.colliders[0].sdf.vdb: file not found: "},
    {"BadBendingEnum", "{" + kRect + R"(, "material": {"bending": "cubic"}})", Kind::Value,
     "material.bending: unknown value \"cubic\" (expected one of \"dihedral\", \"isometric\")"},
    {"BadOutputFormat", "{" + kRect + R"(, "output": {"format": "stl"}})", Kind::Value, "output.format: unknown value \"stl\""},
    {"ZeroOutputEvery", "{" + kRect + R"(, "output": {"every": 0}})", Kind::Value, "output.every: must be in [1, "},
    {"CollidersNotAnArray", withEffects(R"({"colliders": {"sdf": {"plane": {}}}})"), Kind::Format, "effects.colliders: must be an array, got an object"},
    {"ColliderWithoutSdf", withEffects(R"({"colliders": [{"thickness": 0.01}]})"), Kind::Format, "effects.colliders[0].sdf: missing required key"},
    {"TwoShapesInOneSdf", withEffects(R"({"colliders": [{"sdf": {"plane": {}, "sphere": {"radius": 1}}}]})"), Kind::Value,
     "effects.colliders[0].sdf: must name exactly one shape, got 2"},
    {"SphereWithoutRadius", withEffects(R"({"colliders": [{"sdf": {"sphere": {"center": [0, 0, 0]}}}]})"), Kind::Format,
     "effects.colliders[0].sdf.sphere.radius: missing required key"},
    {"ZeroPlaneNormal", withEffects(R"({"colliders": [{"sdf": {"plane": {"normal": [0, 0, 0]}}}]})"), Kind::Value,
     "effects.colliders[0].sdf.plane.normal: must be a non-zero"},
    {"BoxRoundingTooLarge", withEffects(R"({"colliders": [{"sdf": {"box": {"half_extents": [1, 0.2, 1], "rounding": 0.3}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.box.rounding: must be <= the smallest half extent (0.2"},
    {"BoxZeroHalfExtent", withEffects(R"({"colliders": [{"sdf": {"box": {"half_extents": [1, 0, 1]}}}]})"), Kind::Value,
     "effects.colliders[0].sdf.box.half_extents[1]: must be > 0"},
    {"ShortVector", withEffects(R"({"gravity": {"acceleration": [0, -9.81]}})"), Kind::Format,
     "effects.gravity.acceleration: must be an array of 3 numbers [x, y, z], got an array of 2"},
    {"VectorElementWrongType", R"({"cloth": {"rectangle": {"center": [0, "1", 0]}}})", Kind::Format,
     "cloth.rectangle.center[1]: must be a number, got a string"},
    {"EmptyKeys", withEffects(R"({"kinematic_pins": [{"grid_row": 0, "keys": []}]})"), Kind::Value,
     "effects.kinematic_pins[0].keys: must have at least one key"},
    {"NonIncreasingKeyTimes", withEffects(R"({"kinematic_pins": [{"grid_row": 0, "keys": [{"time": 1}, {"time": 1}]}]})"), Kind::Value,
     "effects.kinematic_pins[0].keys[1].time: key times must strictly increase (1 after 1)"},
    {"NegativeKeyTime", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "motion": {"keys": [{"time": -1}]}}]})"), Kind::Value,
     "effects.colliders[0].motion.keys[0].time: must be >= 0"},
    {"KeyWithoutTime", withEffects(R"({"kinematic_pins": [{"grid_row": 0, "keys": [{"translate": [0, 0, 0]}]}]})"), Kind::Format,
     "effects.kinematic_pins[0].keys[0].time: missing required key"},
    {"RotationOnAPin", withEffects(R"({"kinematic_pins": [{"grid_row": 0, "keys": [{"time": 0, "rotate_deg": [0, 0, 0]}]}]})"),
     Kind::Format, "effects.kinematic_pins[0].keys[0].rotate_deg: unknown key"},
    {"GridRowOutOfRange", withEffects(R"({"pins": [{"grid_row": 21}]})"), Kind::Value, "effects.pins[0].grid_row: must be in [0, 20], got 21"},
    {"VertexOutOfRange", withEffects(R"({"pins": [{"vertices": [0, 441]}]})"), Kind::Value,
     "effects.pins[0].vertices[1]: vertex 441 out of range: the cloth has 441 vertices"},
    {"NegativeVertex", withEffects(R"({"pins": [{"vertices": [-1]}]})"), Kind::Value, "effects.pins[0].vertices[0]: must be in [0, 440], got -1"},
    {"VertexTwice", withEffects(R"({"pins": [{"vertices": [3, 3]}]})"), Kind::Value, "effects.pins[0].vertices[1]: vertex 3 listed twice"},
    {"EmptyVertices", withEffects(R"({"pins": [{"vertices": []}]})"), Kind::Value, "effects.pins[0].vertices: must list at least one vertex"},
    {"TwoSelectors", withEffects(R"({"pins": [{"vertices": [0], "grid_row": 0}]})"), Kind::Value, "effects.pins[0]: give only one of"},
    {"NoSelector", withEffects(R"({"pins": [{}]})"), Kind::Format, "effects.pins[0]: missing the vertices to hold"},
    {"PinnedAndKinematic", withEffects(R"({"pins": [{"vertices": [5]}], "kinematic_pins": [{"grid_row": 0, "keys": [{"time": 0}]}]})"),
     Kind::Value, "effects.kinematic_pins[0]: vertex 5 is already held by effects.pins[0]"},
    {"GridRowOnAMesh", R"({"cloth": {"mesh": {"path": "box.obj"}}, "effects": {"pins": [{"grid_row": 0}]}})", Kind::Value,
     "effects.pins[0].grid_row: needs a rectangle cloth"},
    {"ShearOnAMesh", R"({"cloth": {"mesh": {"path": "box.obj"}}, "effects": {"shear": {}}})", Kind::Value, "effects.shear: needs a rectangle cloth"},
    {"ZeroMeshScale", R"({"cloth": {"mesh": {"path": "box.obj", "transform": {"scale": 0}}}})", Kind::Value,
     "cloth.mesh.transform.scale: must be > 0"},
    {"ZeroFrameRate", "{" + kRect + R"(, "frame_rate": 0})", Kind::Value, "frame_rate: must be in (0, 1000000] Hz, got 0"},
    {"ZeroSubsteps", "{" + kRect + R"(, "substeps": 0})", Kind::Value, "substeps: must be in [1, 10000], got 0"},
    {"UnknownVersion", "{" + kRect + R"(, "version": 2})", Kind::Value, "version: unsupported format version 2 (this parser reads version 1)"},
    {"SyntaxErrorWithLine", "{\n  \"cloth\": {\"rectangle\": {}},\n  \"frames\": 10,,\n}", Kind::Format, "parse error at line 3, column 16"},
    {"TrailingGarbage", "{" + kRect + "} x", Kind::Format, "parse error at line 1"},
    {"EmptyText", "", Kind::Format, "parse error at line 1, column 1"},
    {"RootNotAnObject", "[1, 2]", Kind::Format, "(root): a scene must be a JSON object, got an array"},
    {"DuplicateKey", "{" + kRect + R"(, "frames": 1, "frames": 2})", Kind::Format, "frames: duplicate key"},
    {"DuplicateNestedKey", withEffects(R"({"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "friction": 0, "friction": 1}]})"),
     Kind::Format, "effects.colliders[1].friction: duplicate key"},
    {"BadContactSet", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "contacts": "face"}]})"), Kind::Value,
     "effects.colliders[0].contacts: unknown value \"face\" (expected one of \"vertex\", \"vertex+edge\", \"vertex+edge+face\")"},
    {"ContactSetNotAString", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "contacts": ["vertex"]}]})"), Kind::Format,
     "effects.colliders[0].contacts: must be a string, got an array"},
    {"BadResponse", withEffects(R"({"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "response": "soft"}]})"), Kind::Value,
     "effects.colliders[1].response: unknown value \"soft\" (expected one of \"pbd\", \"velocity\", \"split\")"},
    {"ResponseCase", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "response": "PBD"}]})"), Kind::Value,
     "effects.colliders[0].response: unknown value \"PBD\""},
    {"SearchNotAnObject", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": "pgd"}]})"), Kind::Format,
     "effects.colliders[0].search: must be an object, got a string"},
    {"SearchUnknownKey", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"iters": 3}}]})"), Kind::Format,
     "effects.colliders[0].search.iters: unknown key (allowed here: optimizer, iterations, step_size, tolerance, culling, warm_start, reuse)"},
    {"BadKeyInterpolation", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "motion": {"keys": [{"time": 0}], "interpolation": "cubic"}}]})"), Kind::Value,
     "effects.colliders[0].motion.interpolation: unknown value \"cubic\" (expected one of \"linear\", \"catmull-rom\")"},
    {"BadRotationInterpolation", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "motion": {"keys": [{"time": 0}], "rotation": "quat"}}]})"), Kind::Value,
     "effects.colliders[0].motion.rotation: unknown value \"quat\" (expected one of \"slerp\", \"euler\")"},
    {"MotionUnknownKey", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "motion": {"keys": [{"time": 0}], "pivot_m": [0, 0, 0]}}]})"), Kind::Format,
     "effects.colliders[0].motion.pivot_m: unknown key (allowed here: keys, pivot, interpolation, rotation)"},
    {"BadOptimizer", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"optimizer": "newton"}}]})"), Kind::Value,
     "effects.colliders[0].search.optimizer: unknown value \"newton\" (expected one of \"pgd\", \"frank-wolfe\")"},
    {"NegativeIterations", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"iterations": -1}}]})"), Kind::Value,
     "effects.colliders[0].search.iterations: must be in [0, 10000], got -1"},
    {"FractionalIterations", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"iterations": 2.5}}]})"), Kind::Format,
     "effects.colliders[0].search.iterations: must be an integer, got the number 2.5"},
    {"ZeroStepSize", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"step_size": 0}}]})"), Kind::Value,
     "effects.colliders[0].search.step_size: must be > 0, got 0"},
    {"NegativeTolerance", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"tolerance": -1e-3}}]})"), Kind::Value,
     "effects.colliders[0].search.tolerance: must be >= 0, got -0.001"},
    {"CullingNotABool", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "search": {"culling": 1}}]})"), Kind::Format,
     "effects.colliders[0].search.culling: must be a boolean (true or false), got an integer"},
    {"NegativeMargin", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "margin": -0.001}]})"), Kind::Value,
     "effects.colliders[0].margin: must be >= 0, got -0.001"},
    {"NegativeMaxContacts", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "max_contacts": -5}]})"), Kind::Value,
     "effects.colliders[0].max_contacts: must be in [0, 1000000000], got -5"},
    {"FractionalMaxContacts", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "max_contacts": 10.5}]})"), Kind::Format,
     "effects.colliders[0].max_contacts: must be an integer, got the number 10.5"},
    {"NegativeStaticFriction", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "static_friction": -0.1}]})"), Kind::Value,
     "effects.colliders[0].static_friction: must be >= 0, got -0.1"},
    {"NegativeDynamicFriction", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "friction": 0.3, "dynamic_friction": -1}]})"),
     Kind::Value, "effects.colliders[0].dynamic_friction: must be >= 0, got -1"},
    {"DynamicFrictionString", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "dynamic_friction": "0.3"}]})"), Kind::Format,
     "effects.colliders[0].dynamic_friction: must be a number, got a string"},
    {"UnknownColliderKey", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "respones": "split"}]})"), Kind::Format,
     "effects.colliders[0].respones: unknown key (allowed here: sdf, thickness, friction, static_friction, dynamic_friction, "
     "contacts, response, search, margin, max_contacts, element_slack, motion, interpolation, read_path, far_field, "
     "grid, max_depenetration_speed)"},
    {"GridOnAnAnalyticShape", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "grid": "surface"}]})"), Kind::Value,
     "effects.colliders[0].grid: applies to vdb colliders only"},
    {"SampleBesideVdb", withEffects(R"({"colliders": [{"sdf": {"vdb": "box.obj", "sample": {"voxel_size": 0.01}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.sample: applies to analytic shapes only"},
    {"SampleWithoutShape", withEffects(R"({"colliders": [{"sdf": {"sample": {"voxel_size": 0.01}}}]})"),
     Kind::Format, "effects.colliders[0].sdf: must name one shape"},
    {"SampleMissingVoxelSize", withEffects(R"({"colliders": [{"sdf": {"sphere": {"radius": 1}, "sample": {}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.sample.voxel_size: missing required key"},
    {"SampleZeroVoxelSize", withEffects(R"({"colliders": [{"sdf": {"sphere": {"radius": 1}, "sample": {"voxel_size": 0}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.sample.voxel_size: must be > 0, got 0"},
    {"SampleUnknownKey", withEffects(R"({"colliders": [{"sdf": {"sphere": {"radius": 1}, "sample": {"voxel_size": 0.1, "band": 3}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.sample.band: unknown key (allowed here: voxel_size, exterior_voxels, interior_voxels, region)"},
    {"SampleNegativeBand", withEffects(R"({"colliders": [{"sdf": {"sphere": {"radius": 1}, "sample": {"voxel_size": 0.1, "interior_voxels": -1}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.sample.interior_voxels: must be > 0"},
    {"SampleRegionInverted", withEffects(R"({"colliders": [{"sdf": {"plane": {}, "sample": {"voxel_size": 0.1, "region": {"min": [0, 0, 0], "max": [1, 0, 1]}}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.sample.region.max[1]: must be > min, got 0"},
    {"InterpolationOnAnalytic", withEffects(R"({"colliders": [{"sdf": {"sphere": {"radius": 1}}, "interpolation": "triquadratic"}]})"),
     Kind::Value, "effects.colliders[0].interpolation: applies to vdb and sampled colliders only"},
    {"UnionOfOne", withEffects(R"({"colliders": [{"sdf": {"union": [{"sphere": {"radius": 1}}]}}]})"),
     Kind::Value, "effects.colliders[0].sdf.union: must list 2 to 256 shapes, got 1"},
    {"UnionNotAnArray", withEffects(R"({"colliders": [{"sdf": {"union": {"sphere": {"radius": 1}}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.union: must be an array"},
    {"UnionOfVdb", withEffects(R"({"colliders": [{"sdf": {"union": [{"sphere": {"radius": 1}}, {"vdb": "box.obj"}]}}]})"),
     Kind::Format, "effects.colliders[0].sdf.union[1].vdb: unknown key (allowed here: plane, sphere, box, capsule, torus, cone)"},
    {"UnionMemberTwoShapes", withEffects(R"({"colliders": [{"sdf": {"union": [{"sphere": {"radius": 1}}, {"sphere": {"radius": 1}, "plane": {}}]}}]})"),
     Kind::Value, "effects.colliders[0].sdf.union[1]: must name exactly one analytic shape, got 2"},
    {"UnionMemberBadValue", withEffects(R"({"colliders": [{"sdf": {"union": [{"sphere": {"radius": 1}}, {"sphere": {"radius": -1}}]}}]})"),
     Kind::Value, "effects.colliders[0].sdf.union[1].sphere.radius: must be > 0"},
    {"ConeMissingBase", withEffects(R"({"colliders": [{"sdf": {"cone": {"apex": [0, 1, 0], "base_radius": 0.1}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.cone.base: missing required key"},
    {"ConeMissingApex", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0, 0], "base_radius": 0.1}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.cone.apex: missing required key"},
    {"ConeMissingRadius", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0, 0], "apex": [0, 1, 0]}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.cone.base_radius: missing required key"},
    {"ConeZeroRadius", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0, 0], "apex": [0, 1, 0], "base_radius": 0}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.cone.base_radius: must be > 0, got 0"},
    {"ConeNegativeRadius", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0, 0], "apex": [0, 1, 0], "base_radius": -0.1}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.cone.base_radius: must be > 0, got -0.1"},
    {"ConeApexAtBase", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [1, 2, 3], "apex": [1, 2, 3], "base_radius": 0.1}}}]})"),
     Kind::Value, "effects.colliders[0].sdf.cone.apex: must differ from base"},
    {"ConeBaseNotAVector", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0], "apex": [0, 1, 0], "base_radius": 0.1}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.cone.base: must be an array of 3 numbers [x, y, z], got an array of 2"},
    {"ConeUnknownKey", withEffects(R"({"colliders": [{"sdf": {"cone": {"base": [0, 0, 0], "tip": [0, 1, 0], "base_radius": 0.1}}}]})"),
     Kind::Format, "effects.colliders[0].sdf.cone.tip: unknown key (allowed here: base, apex, base_radius)"},
    {"ElementSlackOne", withEffects(R"({"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "element_slack": 1}]})"),
     Kind::Value, "effects.colliders[1].element_slack: must be in [0, 1), got 1"},
    {"DepenetrationSpeedZero", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "max_depenetration_speed": 0}]})"),
     Kind::Value, "effects.colliders[0].max_depenetration_speed: must be > 0, got 0"},
    {"DepenetrationSpeedString", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "max_depenetration_speed": "1"}]})"),
     Kind::Format, "effects.colliders[0].max_depenetration_speed: must be a number, got a string"},
    {"ElementSlackNegative", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "element_slack": -0.1}]})"), Kind::Value,
     "effects.colliders[0].element_slack: must be in [0, 1), got -0.1"},
    {"ElementSlackString", withEffects(R"({"colliders": [{"sdf": {"plane": {}}, "element_slack": "0.1"}]})"), Kind::Format,
     "effects.colliders[0].element_slack: must be a number, got a string"},
    {"JitterWithoutCollider", "{" + kRect + R"(, "metrics": {"jitter": {"vertex": 0}}})", Kind::Value,
     "metrics.jitter: needs a collider to measure against (effects.colliders is empty)"},
    {"JitterColliderOutOfRange", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"collider": 1, "vertex": 0}}})",
     Kind::Value, "metrics.jitter.collider: must be in [0, 0], got 1"},
    {"JitterVertexMissing", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {}}})",
     Kind::Format, "metrics.jitter.vertex: missing required key"},
    {"JitterVertexOutOfRange", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": 441}}})",
     Kind::Value, "metrics.jitter.vertex: vertex 441 out of range: the cloth has 441 vertices"},
    {"JitterVertexNotANumber", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": "mid"}}})",
     Kind::Format, "metrics.jitter.vertex: must be a vertex index or {\"grid_row\": r, \"grid_column\": c}, got a string"},
    {"JitterGridRowOutOfRange", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": {"grid_row": 21, "grid_column": 0}}}})",
     Kind::Value, "metrics.jitter.vertex.grid_row: must be in [0, 20], got 21"},
    {"JitterGridColumnMissing", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": {"grid_row": 2}}}})",
     Kind::Format, "metrics.jitter.vertex.grid_column: missing required key"},
    {"JitterNegativeStart", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": 0, "start": -1}}})",
     Kind::Value, "metrics.jitter.start: must be >= 0 s, got -1"},
    {"JitterNegativeContactDistance", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": 0, "contact_distance": -0.001}}})",
     Kind::Value, "metrics.jitter.contact_distance: must be >= 0, got -0.001"},
    {"JitterUnknownKey", "{" + kRect + R"(, "effects": {"colliders": [{"sdf": {"plane": {}}}]}, "metrics": {"jitter": {"vertex": 0, "from": 1}}})",
     Kind::Format, "metrics.jitter.from: unknown key (allowed here: collider, vertex, start, contact_distance)"},
    {"UnknownMetricsKey", "{" + kRect + R"(, "metrics": {"energy": {}}})", Kind::Format,
     "metrics.energy: unknown key (allowed here: jitter)"},
    {"TooDeepNesting", "{" + kRect + R"(, "description": )" + std::string(100, '[') + std::string(100, ']') + "}", Kind::Format,
     "description" + [] { std::string s; for (int i = 0; i < 63; ++i) s += "[0]"; return s; }() + ": nested deeper than 64 levels"},
};

class SceneBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneBadInput, ThrowsTypedErrorWithKeyPath)
{
    const BadCase& c = GetParam();
    try {
        parse(c.text);
        FAIL() << "accepted: " << c.text.substr(0, 200);
    } catch (const Error& e) {
        const std::string msg = e.what();
        switch (c.kind) {
        case Kind::Format: EXPECT_NE(dynamic_cast<const FormatError*>(&e), nullptr) << "not a FormatError: " << msg; break;
        case Kind::Value: EXPECT_NE(dynamic_cast<const ValueError*>(&e), nullptr) << "not a ValueError: " << msg; break;
        case Kind::Io: EXPECT_NE(dynamic_cast<const IoError*>(&e), nullptr) << "not an IoError: " << msg; break;
        }
        EXPECT_EQ(msg.rfind("t.json: ", 0), 0u) << msg;
        EXPECT_NE(msg.find("t.json: " + c.message), std::string::npos) << "message: " << msg << "\nexpected: " << c.message;
    }
}

INSTANTIATE_TEST_SUITE_P(Table, SceneBadInput, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

TEST(SceneBadInputNames, CaseNamesAreUnique)
{
    std::set<std::string> names;
    for (const BadCase& c : kBadCases) EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_GE(kBadCases.size(), 25u);
}

// ---- sampled and union shapes -------------------------------------------------------------

TEST(SceneParse, SampleKeyBesideAnAnalyticShape)
{
    const SceneDesc s = parse(withEffects(R"({"colliders": [
        {"sdf": {"box": {"half_extents": [0.5, 0.01, 0.5]}, "sample": {"voxel_size": 0.004}}, "interpolation": "trilinear"},
        {"sdf": {"sample": {"voxel_size": 0.02, "exterior_voxels": 5, "interior_voxels": 2.5,
                            "region": {"min": [-1, -0.2, -1], "max": [1, 0, 1]}}, "plane": {}}},
        {"sdf": {"sphere": {"radius": 0.1}}}]})"));
    const auto& c = s.effects.colliders;
    ASSERT_EQ(c.size(), 3u);
    ASSERT_TRUE(c[0].sample.has_value());
    EXPECT_TRUE(std::holds_alternative<BoxColliderDesc>(c[0].shape));
    EXPECT_FLOAT_EQ(c[0].sample->voxelSizeM, 0.004f);
    EXPECT_FALSE(c[0].sample->exteriorVoxels.has_value()); // defaults: 3 voxels, or to the shell
    EXPECT_FLOAT_EQ(c[0].sample->interiorVoxels, 3.f);
    EXPECT_FALSE(c[0].sample->region.has_value());
    EXPECT_EQ(c[0].sample->interpolation, SdfInterpolation::Trilinear);
    ASSERT_TRUE(c[1].sample.has_value()); // "sample" before the shape key is fine too
    EXPECT_TRUE(std::holds_alternative<PlaneColliderDesc>(c[1].shape));
    EXPECT_FLOAT_EQ(c[1].sample->exteriorVoxels.value_or(0.f), 5.f);
    EXPECT_FLOAT_EQ(c[1].sample->interiorVoxels, 2.5f);
    ASSERT_TRUE(c[1].sample->region.has_value());
    EXPECT_FLOAT_EQ(c[1].sample->region->min.y, -0.2f);
    EXPECT_FLOAT_EQ(c[1].sample->region->max.x, 1.f);
    EXPECT_EQ(c[1].sample->interpolation, SdfInterpolation::TriquadraticBSpline); // the default
    EXPECT_FALSE(c[2].sample.has_value());
    EXPECT_NE(describeScene(s).find("sampled at 0.004 m voxels"), std::string::npos) << describeScene(s);
}

TEST(SceneParse, UnionOfAnalyticShapes)
{
    const SceneDesc s = parse(withEffects(R"({"colliders": [{"sdf": {"union": [
        {"sphere": {"center": [-0.1, 0, 0], "radius": 0.09}},
        {"box": {"half_extents": [0.1, 0.2, 0.3]}},
        {"cone": {"base": [0, 0, 0], "apex": [0, 1, 0], "base_radius": 0.2}}], "sample": {"voxel_size": 0.01}}}]})"));
    const auto* u = std::get_if<UnionColliderDesc>(&s.effects.colliders.at(0).shape);
    ASSERT_NE(u, nullptr);
    ASSERT_EQ(u->members.size(), 3u);
    EXPECT_FLOAT_EQ(std::get<SphereColliderDesc>(u->members[0]).radiusM, 0.09f);
    EXPECT_FLOAT_EQ(std::get<BoxColliderDesc>(u->members[1]).halfExtentsM.z, 0.3f);
    EXPECT_FLOAT_EQ(std::get<ConeColliderDesc>(u->members[2]).baseRadiusM, 0.2f);
    EXPECT_TRUE(s.effects.colliders[0].sample.has_value());
    EXPECT_NE(describeScene(s).find("union of 3 shapes"), std::string::npos);
}

} // namespace
