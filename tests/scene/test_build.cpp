// buildSimulation: every shipped scene builds exactly the effects it names, in the documented
// order; errors name the scene's key path; and the built simulations behave physically (a drape
// comes to rest on a sphere without sinking in, pins hold to the bit, an undamped swing does not
// gain energy, the result does not depend on the thread count).
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>

#include "util/test_paths.h"

#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {

std::string scenePath(const std::string& name) { return test::sourceDir() + "/data/scenes/" + name; }

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream out(path);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

std::vector<std::string> effectNames(const Simulation& sim)
{
    std::vector<std::string> names;
    for (const auto& e : sim.solver->effects()) names.push_back(e->name());
    return names;
}

/// The names buildSimulation must produce for `scene`, in the documented order.
std::vector<std::string> expectedNames(const SceneDesc& scene)
{
    const EffectsDesc& e = scene.effects;
    std::vector<std::string> n;
    if (e.gravity) n.push_back("gravity");
    if (e.wind) n.push_back("wind");
    if (e.stretch) n.push_back("stretch");
    if (e.shear) n.push_back("shear");
    if (e.bending) n.push_back("bending");
    for (std::size_t i = 0; i < e.pins.size(); ++i) n.push_back("pins");
    for (std::size_t i = 0; i < e.kinematicPins.size(); ++i) n.push_back("kinematic_pins");
    if (e.tethers && e.stretch && !(e.pins.empty() && e.kinematicPins.empty())) n.push_back("tethers");
    for (std::size_t i = 0; i < e.colliders.size(); ++i) n.push_back("collider");
    if (e.stretch && e.stretch->strainLimit) n.push_back("strain_limit");
    if (e.damping) n.push_back("damping");
    return n;
}

float maxSpeed(const ClothState& s)
{
    float m = 0.f;
    for (const Vec3f& v : s.v) m = std::max(m, length(v));
    return m;
}

bool allFinite(const ClothState& s)
{
    for (std::size_t i = 0; i < s.x.size(); ++i)
        if (!isFinite(s.x[i]) || !isFinite(s.v[i])) return false;
    return true;
}

/// Replaces the first occurrence of `from` in `text` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

} // namespace

// ---- the effect list ---------------------------------------------------------------------

TEST(BuildSimulation, EveryShippedSceneBuildsExactlyTheEffectsItNames)
{
    struct Case {
        const char* file;
        std::vector<std::string> names;
    };
    const std::vector<Case> cases = {
        {"drag-plane.json", {"gravity", "stretch", "shear", "bending", "kinematic_pins", "tethers", "collider", "strain_limit"}},
        {"drape-box.json", {"gravity", "stretch", "shear", "bending", "collider", "collider", "strain_limit"}},
        {"drape-sphere.json",
         {"gravity", "stretch", "shear", "bending", "collider", "collider", "strain_limit", "damping"}},
        {"flag-wind.json", {"gravity", "wind", "stretch", "shear", "bending", "pins", "tethers", "strain_limit"}},
        {"hang.json", {"gravity", "stretch", "shear", "bending", "pins", "tethers", "strain_limit", "damping"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file);
        const SceneDesc scene = loadScene(scenePath(c.file));
        const Simulation sim = buildSimulation(scene);
        ASSERT_TRUE(sim.solver);
        EXPECT_EQ(effectNames(sim), c.names);
        EXPECT_EQ(effectNames(sim), expectedNames(scene));
        EXPECT_EQ(sim.solver->settings().substeps, scene.substeps);
        EXPECT_EQ(sim.frameDt, float(scene.frameDtS()));
        const std::size_t n = scene.cloth.knownVertexCount();
        EXPECT_EQ(sim.solver->model().vertexCount(), n);
        EXPECT_EQ(sim.state.x.size(), n);
        EXPECT_EQ(sim.state.v.size(), n);
        EXPECT_EQ(sim.state.xPrev.size(), n);
        EXPECT_EQ(sim.state.x, sim.solver->model().rest.positions);
        EXPECT_EQ(sim.state.time, 0.0);
    }
}

TEST(BuildSimulation, BakedBoxSceneBuildsFromAFreshBake)
{
    // drape-box-vdb.json needs box.vdb beside it: bake the shipped box into a scratch folder and
    // point a copy of the scene there.
    const std::string dir = test::scratchDir("BuildSimulation.BakedBox");
    BakeSettings bs;
    bs.voxelSize = 0.02;
    const BakeResult baked = bakeMeshFile(test::sourceDir() + "/data/meshes/box.obj", bs);
    ASSERT_TRUE(baked.grid);
    writeVdb(dir + "/box.vdb", {baked.grid});
    const std::string json = readText(scenePath("drape-box-vdb.json"));
    ASSERT_NE(json.find("\"box.vdb\""), std::string::npos);
    writeText(dir + "/drape-box-vdb.json", json);
    const SceneDesc scene = loadScene(dir + "/drape-box-vdb.json");
    Simulation sim = buildSimulation(scene);
    EXPECT_EQ(effectNames(sim), (std::vector<std::string>{"gravity", "stretch", "shear", "bending", "collider",
                                                          "collider", "strain_limit"}));
    EXPECT_NE(sim.solver->explain().find("box.vdb"), std::string::npos) << sim.solver->explain();
    for (int f = 0; f < 5; ++f) sim.solver->step(sim.state, sim.frameDt);
    EXPECT_TRUE(allFinite(sim.state));
}

TEST(BuildSimulation, AGridWhoseBandIsNarrowerThanTheContactShellIsWidenedToIt)
{
    // A sphere baked with a 2 mm band, under the default 5 mm thickness: the collider's grid
    // reaches half a voxel past the shell; with a 1 mm thickness the grid is used as given.
    initializeOpenVdb();
    const std::string dir = test::scratchDir("BuildSimulation.WidenedBand");
    writeVdb(dir + "/narrow.vdb", {openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
                                      0.1f, openvdb::Vec3f(0.f, 0.5f, 0.f), 0.001f, 2.f)});
    const auto build = [&](const char* thickness) {
        return buildSimulation(parseScene(std::string(R"({ "cloth": { "rectangle": { "columns": 5, "rows": 5 } },
            "material": { "thickness": )") + thickness + R"( },
            "effects": { "colliders": [ { "sdf": { "vdb": "narrow.vdb" } } ] } })", dir, "narrow.json"));
    };
    const Simulation shell = build("0.005");
    const auto* wide = dynamic_cast<const VdbSdf*>(&shell.colliders[0]->sdf());
    ASSERT_NE(wide, nullptr);
    EXPECT_FLOAT_EQ(wide->bakedBackground(), 0.002f);
    EXPECT_GE(wide->background(), 0.0055f);
    EXPECT_LE(wide->background(), 0.0065f);
    EXPECT_NE(shell.solver->explain().find("widened"), std::string::npos) << shell.solver->explain();
    Vec3f g;
    EXPECT_NEAR(wide->wsValueAndGradient({0.f, 0.5f + 0.1f + 0.004f, 0.f}, &g), 0.004f, 1e-4f);
    EXPECT_GT(length(g), 0.9f);

    const Simulation thin = build("0.001");
    const auto* given = dynamic_cast<const VdbSdf*>(&thin.colliders[0]->sdf());
    ASSERT_NE(given, nullptr);
    EXPECT_EQ(given->background(), given->bakedBackground());
    EXPECT_EQ(thin.solver->explain().find("widened"), std::string::npos);
}

TEST(BuildSimulation, OnlyTheNamedEffectsAreBuilt)
{
    const SceneDesc scene = parseScene(R"({
        "cloth": { "rectangle": { "columns": 5, "rows": 4 } },
        "effects": { "stretch": {}, "gravity": {} }
    })", "", "gs.json");
    const Simulation sim = buildSimulation(scene);
    EXPECT_EQ(effectNames(sim), (std::vector<std::string>{"gravity", "stretch", "strain_limit"}));
    EXPECT_EQ(sim.solver->model().vertexCount(), 20u);
    EXPECT_EQ(sim.solver->settings().substeps, 20);
    EXPECT_EQ(sim.frameDt, 0.01f);

    const SceneDesc none = parseScene(R"({ "cloth": { "rectangle": {} } })", "", "none.json");
    EXPECT_TRUE(buildSimulation(none).solver->effects().empty());
}

TEST(BuildSimulation, EffectsComeInTheDocumentedOrderWhateverTheFileOrder)
{
    const SceneDesc scene = parseScene(R"({
        "frame_rate": 50, "substeps": 3,
        "cloth": { "rectangle": { "columns": 6, "rows": 6 } },
        "effects": {
          "damping": { "coefficient": 0.5 },
          "colliders": [ { "sdf": { "plane": {} } }, { "sdf": { "sphere": { "radius": 0.2 } },
                           "motion": { "keys": [ { "time": 0 }, { "time": 1, "rotate_deg": [0, 90, 0] } ] } } ],
          "kinematic_pins": [ { "vertices": [35, 34], "keys": [ { "time": 0 }, { "time": 1, "translate": [1, 0, 0] } ] } ],
          "pins": [ { "vertices": [7] }, { "grid_column": 0 } ],
          "tethers": {},
          "bending": { "model": "isometric" },
          "shear": {},
          "stretch": {},
          "wind": { "velocity": [1, 0, 0] },
          "gravity": { "acceleration": [0, -1, 0] }
        }
    })", "", "all.json");
    const Simulation sim = buildSimulation(scene);
    EXPECT_EQ(effectNames(sim),
              (std::vector<std::string>{"gravity", "wind", "stretch", "shear", "bending", "pins", "pins",
                                        "kinematic_pins", "tethers", "collider", "collider", "strain_limit",
                                        "damping"}));
    EXPECT_EQ(sim.solver->settings().substeps, 3);
    EXPECT_EQ(sim.frameDt, float(1.0 / 50.0));
    // Pins and kinematic pins took the vertices' inverse mass; no other vertex lost it.
    const ClothModel& m = sim.solver->model();
    std::vector<bool> held(m.vertexCount(), false);
    held[7] = held[34] = held[35] = true;
    for (int r = 0; r < 6; ++r) held[r * 6] = true;
    for (std::size_t i = 0; i < m.vertexCount(); ++i) EXPECT_EQ(m.invMass[i] == 0.f, held[i]) << i;
    // The effect parameters reach the effects.
    const std::string explain = sim.solver->explain();
    EXPECT_NE(explain.find("acceleration (0, -1, 0)"), std::string::npos) << explain;
    EXPECT_NE(explain.find("wind: velocity (1, 0, 0) m/s, drag 1, lift 0, air density 1.2 kg/m^3"),
              std::string::npos)
        << explain;
    EXPECT_NE(explain.find("coefficient 0.5 1/s"), std::string::npos) << explain;
    EXPECT_NE(explain.find("isometric"), std::string::npos) << explain;
}

// ---- colliders: settings and Simulation::colliders ---------------------------------------

TEST(BuildSimulation, CollidersAreListedInSceneOrderWithTheirSettings)
{
    const SceneDesc scene = parseScene(R"({
        "cloth": { "rectangle": { "columns": 6, "rows": 6 } },
        "material": { "thickness": 0.004, "friction": 0.25 },
        "effects": {
          "gravity": {},
          "colliders": [
            { "sdf": { "plane": {} } },
            { "sdf": { "sphere": { "center": [0, 0.5, 0], "radius": 0.2 } }, "thickness": 0.01, "contacts": "vertex",
              "response": "pbd", "friction": 0.6, "dynamic_friction": 0.4, "margin": 0.003, "max_contacts": 77,
              "search": { "optimizer": "frank-wolfe", "iterations": 7, "step_size": 0.5, "tolerance": 0.01, "culling": false,
                          "warm_start": false },
              "motion": { "keys": [ { "time": 0 }, { "time": 1, "translate": [2, 0, 0] } ] } },
            { "sdf": { "box": { "half_extents": [0.1, 0.1, 0.1] } }, "contacts": "vertex+edge", "response": "velocity",
              "static_friction": 0.1 }
          ],
          "damping": {}
        }
    })", "", "colliders.json");
    const Simulation sim = buildSimulation(scene);
    ASSERT_EQ(sim.colliders.size(), 3u);
    // The same objects as the solver's "collider" effects, in the same order.
    std::vector<const Effect*> fromSolver;
    for (const auto& e : sim.solver->effects())
        if (e->name() == "collider") fromSolver.push_back(e.get());
    ASSERT_EQ(fromSolver.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        ASSERT_NE(sim.colliders[i], nullptr);
        EXPECT_EQ(static_cast<const Effect*>(sim.colliders[i]), fromSolver[i]) << i;
    }

    // Defaults: those of ColliderSettings, thickness and friction from the material.
    const ColliderSettings defaults;
    const ColliderSettings& a = sim.colliders[0]->settings();
    EXPECT_EQ(a.label, "plane");
    EXPECT_FLOAT_EQ(a.detect.thickness, 0.004f);
    EXPECT_FLOAT_EQ(a.staticFriction, 0.25f);
    EXPECT_FLOAT_EQ(a.dynamicFriction, 0.25f);
    EXPECT_EQ(a.detect.set, defaults.detect.set);
    EXPECT_EQ(a.detect.set, ContactSet::VertexEdgeFace);
    EXPECT_EQ(a.response, defaults.response);
    EXPECT_EQ(a.response, ContactResponse::Split);
    EXPECT_EQ(a.detect.search.optimizer, defaults.detect.search.optimizer);
    EXPECT_EQ(a.detect.search.iterations, defaults.detect.search.iterations);
    EXPECT_EQ(a.detect.search.stepSize, defaults.detect.search.stepSize);
    EXPECT_EQ(a.detect.search.tolerance, defaults.detect.search.tolerance);
    EXPECT_EQ(a.detect.culling, defaults.detect.culling);
    EXPECT_EQ(a.detect.margin, defaults.detect.margin);
    EXPECT_EQ(a.detect.maxContacts, defaults.detect.maxContacts);
    EXPECT_FALSE(a.motion.has_value());

    // Every key reaches the effect.
    const ColliderSettings& b = sim.colliders[1]->settings();
    EXPECT_EQ(b.label, "sphere");
    EXPECT_FLOAT_EQ(b.detect.thickness, 0.01f);
    EXPECT_FLOAT_EQ(b.staticFriction, 0.6f);
    EXPECT_FLOAT_EQ(b.dynamicFriction, 0.4f);
    EXPECT_EQ(b.detect.set, ContactSet::Vertex);
    EXPECT_EQ(b.response, ContactResponse::Pbd);
    EXPECT_EQ(b.detect.search.optimizer, ContactOptimizer::FrankWolfe);
    EXPECT_EQ(b.detect.search.iterations, 7);
    EXPECT_FLOAT_EQ(b.detect.search.stepSize, 0.5f);
    EXPECT_FLOAT_EQ(b.detect.search.tolerance, 0.01f);
    EXPECT_FALSE(b.detect.culling);
    EXPECT_FLOAT_EQ(b.detect.margin, 0.003f);
    EXPECT_EQ(b.detect.maxContacts, 77u);
    ASSERT_TRUE(b.motion.has_value());
    // The sphere's own frame and its motion: the centre is inside by the radius, and at t = 0.5
    // the collider has moved 1 m along +x.
    EXPECT_NEAR(sim.colliders[1]->sdf().wsValue({0.f, 0.5f, 0.f}), -0.2f, 1e-5f);
    const RigidTransform half = sim.colliders[1]->transformAt(0.5);
    EXPECT_NEAR(half.apply({0.f, 0.f, 0.f}).x, 1.f, 1e-5f);
    EXPECT_NEAR(sim.colliders[0]->transformAt(0.5).apply({1.f, 2.f, 3.f}).z, 3.f, 0.f);

    const ColliderSettings& c = sim.colliders[2]->settings();
    EXPECT_EQ(c.label, "box");
    EXPECT_EQ(c.detect.set, ContactSet::VertexEdge);
    EXPECT_EQ(c.response, ContactResponse::Velocity);
    EXPECT_FLOAT_EQ(c.staticFriction, 0.1f);
    EXPECT_FLOAT_EQ(c.dynamicFriction, 0.25f);

    // The desc's settings are what buildSimulation gives the collider.
    const ColliderSettings& built = sim.colliders[1]->settings();
    EXPECT_EQ(built.detect.search.iterations, 7);
    EXPECT_FALSE(built.detect.warmStart);
    EXPECT_TRUE(sim.colliders[0]->settings().detect.warmStart); // the default
    EXPECT_EQ(built.detect.maxContacts, 77u);
    EXPECT_FALSE(scene.effects.colliders[1].settings.motion.has_value()); // buildSimulation adds motion and label
    EXPECT_TRUE(built.motion.has_value());

    // Nothing collides before the first step.
    for (const ColliderEffect* e : sim.colliders) EXPECT_EQ(e->stats().detections, 0u);
}

TEST(BuildSimulation, SimulationCollidersSurviveAMoveAndAreEmptyWithoutColliders)
{
    Simulation a = buildSimulation(loadScene(scenePath("drape-sphere.json")));
    ASSERT_EQ(a.colliders.size(), 2u);
    const ColliderEffect* first = a.colliders[0];
    Simulation b = std::move(a);
    ASSERT_EQ(b.colliders.size(), 2u);
    EXPECT_EQ(b.colliders[0], first);
    EXPECT_EQ(b.colliders[0]->settings().label, "sphere");
    EXPECT_EQ(b.colliders[1]->settings().label, "plane");
    b.solver->step(b.state, b.frameDt);
    EXPECT_GE(b.colliders[0]->stats().detections, 1u);

    EXPECT_TRUE(buildSimulation(loadScene(scenePath("hang.json"))).colliders.empty());
    EXPECT_TRUE(buildSimulation(loadScene(scenePath("flag-wind.json"))).colliders.empty());
}

namespace {

/// An 11 x 11 cloth lying on the plane y = 0 at its contact distance (thickness 5 mm), under
/// gravity. (Starting inside the shell would launch it: every response pushes a point out at
/// depth / h.)
std::string restingOnAPlane(const std::string& colliderExtra)
{
    return R"({ "frames": 10,
        "cloth": { "rectangle": { "columns": 11, "rows": 11, "center": [0, 0.005, 0] } },
        "material": { "thickness": 0.005 },
        "effects": { "gravity": {}, "stretch": {}, "bending": {},
                     "colliders": [ { "sdf": { "plane": {} })" + colliderExtra + R"( } ] } })";
}

/// The contact metrics after each of `frames` frames.
std::vector<FrameMetrics> contactMetricsPerFrame(const SceneDesc& scene, int frames)
{
    Simulation sim = buildSimulation(scene);
    std::vector<FrameMetrics> out;
    for (int f = 0; f < frames; ++f) {
        sim.solver->step(sim.state, sim.frameDt);
        FrameMetrics m = measureFrame(sim.solver->model(), sim.state, {0.f, -9.81f, 0.f});
        addContactMetrics(m, {sim.colliders.begin(), sim.colliders.end()});
        out.push_back(m);
    }
    EXPECT_TRUE(allFinite(sim.state));
    return out;
}

} // namespace

TEST(BuildSimulation, ContactMetricsOfAClothRestingOnAPlane)
{
    const std::size_t elements = 121u + (2u * 110u + 100u) + 200u; // vertices, edges (with diagonals), faces
    for (const char* extra : {"", R"(, "contacts": "vertex", "response": "pbd")", R"(, "response": "pbd")",
                              R"(, "response": "velocity")", R"(, "contacts": "vertex+edge", "search": { "culling": false })"}) {
        SCOPED_TRACE(extra);
        const SceneDesc scene = parseScene(restingOnAPlane(extra), "", "rest.json");
        const ColliderDesc& desc = scene.effects.colliders[0];
        const std::vector<FrameMetrics> frames = contactMetricsPerFrame(scene, 10);
        std::size_t most = 0;
        for (const FrameMetrics& m : frames) {
            most = std::max(most, m.contacts);
            EXPECT_EQ(m.contacts, m.vertexContacts + m.edgeContacts + m.faceContacts);
            EXPECT_LE(m.contacts, elements);
            EXPECT_GE(m.maxPenetration, m.meanPenetration);
            EXPECT_GE(m.meanPenetration, 0.f);
            EXPECT_LE(m.maxPenetration, 0.005f + 1e-3f); // not deeper than the shell (and a little)
            EXPECT_EQ(m.contactOverflow, 0u);
            if (desc.settings.detect.set == ContactSet::Vertex) {
                EXPECT_EQ(m.edgeContacts + m.faceContacts, 0u);
                EXPECT_EQ(m.culled, 0u);
            }
            if (desc.settings.detect.set == ContactSet::VertexEdge) {
                EXPECT_EQ(m.faceContacts, 0u);
            }
            if (!desc.settings.detect.culling) {
                EXPECT_EQ(m.culled, 0u);
            }
        }
        const FrameMetrics& m = frames.back();
        std::printf("resting on a plane%s: last frame %zu contacts (%zu vertex, %zu edge, %zu face), %zu culled, "
                    "penetration max %.3g m, mean %.3g m; at most %zu contacts in a frame\n",
                    extra, m.contacts, m.vertexContacts, m.edgeContacts, m.faceContacts, m.culled,
                    double(m.maxPenetration), double(m.meanPenetration), most);
        // Resting: in contact at the end. The "velocity" response (the paper's baseline) bounces,
        // so it only has to touch in some frame.
        if (desc.settings.response == ContactResponse::Velocity) {
            EXPECT_GT(most, 0u);
        } else {
            EXPECT_GE(m.vertexContacts, 100u) << "most of the 121 vertices lie on the plane";
        }
    }

    // A full buffer keeps max_contacts and counts the rest, run-long.
    const SceneDesc capped = parseScene(restingOnAPlane(R"(, "max_contacts": 10)"), "", "capped.json");
    const std::vector<FrameMetrics> c = contactMetricsPerFrame(capped, 3);
    for (const FrameMetrics& m : c) EXPECT_LE(m.contacts, 10u);
    EXPECT_EQ(c.back().contacts, 10u);
    EXPECT_GT(c.back().contactOverflow, c.front().contactOverflow); // a running total

    // No collider: every contact column is 0.
    const SceneDesc none = parseScene(R"({ "cloth": { "rectangle": { "columns": 5, "rows": 5, "center": [0, 0, 0] } },
        "effects": { "gravity": {} } })", "", "none.json");
    const FrameMetrics n = contactMetricsPerFrame(none, 2).back();
    EXPECT_EQ(n.contacts + n.vertexContacts + n.edgeContacts + n.faceContacts + n.culled + n.contactOverflow, 0u);
    EXPECT_EQ(n.maxPenetration, 0.f);
    EXPECT_EQ(n.meanPenetration, 0.f);
}

TEST(BuildSimulation, ContactMetricsSumOverColliders)
{
    // drape-sphere.json after the cloth has reached the sphere: the sums are the colliders' own.
    Simulation sim = buildSimulation(loadScene(scenePath("drape-sphere.json")));
    for (int f = 0; f < 40; ++f) sim.solver->step(sim.state, sim.frameDt);
    FrameMetrics m;
    addContactMetrics(m, {sim.colliders.begin(), sim.colliders.end()});
    std::size_t contacts = 0, culled = 0;
    float maxPen = 0.f;
    for (const ColliderEffect* c : sim.colliders) {
        const ColliderStats s = c->stats();
        contacts += s.detect.contacts();
        culled += s.detect.edgesCulled + s.detect.facesCulled;
        maxPen = std::max(maxPen, s.maxPenetration);
    }
    EXPECT_GT(m.contacts, 0u) << "the cloth lies on the sphere after 0.4 s";
    EXPECT_EQ(m.contacts, contacts);
    EXPECT_EQ(m.culled, culled);
    EXPECT_EQ(m.maxPenetration, maxPen);
    EXPECT_GE(m.maxPenetration, m.meanPenetration);
    // The floor is far below and culls (nearly) every edge and face.
    EXPECT_GT(sim.colliders[1]->stats().detect.edgesCulled + sim.colliders[1]->stats().detect.facesCulled, 0u);
}

// ---- errors ------------------------------------------------------------------------------

namespace {

/// A one-voxel fog volume named "density": a float grid that is not a level set.
openvdb::FloatGrid::Ptr fogVolume()
{
    initializeOpenVdb();
    openvdb::FloatGrid::Ptr fog = openvdb::FloatGrid::create(0.f);
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    fog->setName("density");
    fog->tree().setValue(openvdb::Coord(0, 0, 0), 1.f);
    return fog;
}

} // namespace

TEST(BuildSimulation, AVdbColliderTakesTheGridItNames)
{
    // A file with a fog volume first and two level sets: the collider is the one it names,
    // and a name the file lacks is an error listing the float grids.
    const std::string dir = test::scratchDir("BuildSimulation.NamedGrid");
    initializeOpenVdb();
    const openvdb::FloatGrid::Ptr fog = fogVolume();
    auto small = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.1f, openvdb::Vec3f(0.f), 0.01f);
    small->setName("small");
    auto large = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.3f, openvdb::Vec3f(0.f), 0.01f);
    large->setName("large");
    writeVdb(dir + "/spheres.vdb", {fog, small, large});
    const auto build = [&](const std::string& grid) {
        return buildSimulation(parseScene(R"({"cloth": {"rectangle": {"columns": 3, "rows": 3}},
            "effects": {"colliders": [{"sdf": {"vdb": "spheres.vdb"})" + grid + "}]}}", dir, "named.json"));
    };
    // Within the 3-voxel band of the sphere named, saturated or deep inside the other.
    for (const char* name : {"small", "large"}) {
        const Simulation sim = build(std::string(R"(, "grid": ")") + name + "\"");
        const float r = name[0] == 's' ? 0.1f : 0.3f;
        EXPECT_NEAR(sim.colliders[0]->sdf().wsValue({0.f, r + 0.015f, 0.f}), 0.015f, 0.002f) << name;
        EXPECT_NE(sim.colliders[0]->describe().find("spheres.vdb"), std::string::npos);
    }
    // Unnamed: the first level set by name (OpenVDB lists a file's grids by name).
    EXPECT_NEAR(build("").colliders[0]->sdf().wsValue({0.f, 0.315f, 0.f}), 0.015f, 0.002f);
    try {
        build(R"(, "grid": "surface")");
        FAIL() << "a grid the file lacks was accepted";
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("named.json: effects.colliders[0].sdf.vdb: "), std::string::npos) << what;
        EXPECT_NE(what.find("no float grid named 'surface'"), std::string::npos) << what;
        EXPECT_NE(what.find("large"), std::string::npos) << what;
    }
}

TEST(BuildSimulation, RefusesAGridThatIsNotALevelSet)
{
    const std::string dir = test::scratchDir("BuildSimulation.FogVolume");
    initializeOpenVdb();
    const openvdb::FloatGrid::Ptr fog = fogVolume();
    const std::string path = dir + "/fog.vdb";
    writeVdb(path, {fog});
    const SceneDesc scene = parseScene(R"({
        "cloth": { "rectangle": { "columns": 3, "rows": 3 } },
        "effects": { "colliders": [ { "sdf": { "plane": {} } }, { "sdf": { "vdb": "fog.vdb" } } ] }
    })", dir, "fog-scene.json");
    try {
        buildSimulation(scene);
        FAIL() << "a fog volume was accepted as a collider";
    } catch (const ValueError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("fog-scene.json"), std::string::npos) << what;
        EXPECT_NE(what.find("effects.colliders[1].sdf.vdb"), std::string::npos) << what;
        EXPECT_NE(what.find("fog.vdb"), std::string::npos) << what;
        EXPECT_NE(what.find("level set"), std::string::npos) << what;
    }
}

TEST(BuildSimulation, RefusesSlerpKeysHalfATurnApartNamingTheFileAndKey)
{
    const char* text = R"({
        "cloth": { "rectangle": { "columns": 3, "rows": 3 } },
        "effects": { "colliders": [ { "sdf": { "plane": {} } }, { "sdf": { "sphere": { "radius": 0.2 } },
                       "motion": { "keys": [ { "time": 0 }, { "time": 1, "rotate_deg": [0, 0, 200] } ]ROT } } ] }
    })";
    const auto withRotation = [&](const std::string& rot) {
        std::string s = text;
        return parseScene(s.replace(s.find("ROT"), 3, rot), "", "spin.json");
    };
    try {
        buildSimulation(withRotation(""));
        FAIL() << "slerp took 200 degrees between two keys";
    } catch (const ValueError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("spin.json: effects.colliders[1].motion.keys: keyframes: keys 0 and 1 turn by 200 degrees"),
                  std::string::npos)
            << what;
    }
    const Simulation sim = buildSimulation(withRotation(R"(, "rotation": "euler")"));
    EXPECT_EQ(sim.colliders[1]->settings().motion->settings().rotation, RotationInterpolation::Euler);
}

TEST(BuildSimulation, RefusesALevelSetThatMeansSomethingElse)
{
    const std::string dir = test::scratchDir("BuildSimulation.Meaning");
    initializeOpenVdb();
    // A 3-voxel ball's worth of values: negative at the centre, positive around it.
    const auto grid = [](float background, float inside, float outside) {
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(background);
        g->setGridClass(openvdb::GRID_LEVEL_SET);
        g->setName("surface");
        g->setTransform(openvdb::math::Transform::createLinearTransform(0.01));
        for (int i = -2; i <= 2; ++i)
            for (int j = -2; j <= 2; ++j)
                for (int k = -2; k <= 2; ++k)
                    g->tree().setValue(openvdb::Coord(i, j, k), i == 0 && j == 0 && k == 0 ? inside : outside);
        return g;
    };
    struct Case {
        const char* name;
        openvdb::FloatGrid::Ptr grid;
        const char* says;
    };
    const std::vector<Case> cases = {
        {"inverted", grid(-0.03f, 0.01f, -0.01f), "sign is inverted"},
        {"unsigned", grid(0.03f, 0.f, 0.01f), "unsigned distance field"},
        {"empty", openvdb::FloatGrid::create(0.03f), "no active voxels"},
    };
    cases[2].grid->setGridClass(openvdb::GRID_LEVEL_SET);
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        writeVdb(dir + "/" + c.name + ".vdb", {c.grid});
        const SceneDesc scene = parseScene(std::string(R"({
            "cloth": { "rectangle": { "columns": 3, "rows": 3 } },
            "effects": { "colliders": [ { "sdf": { "vdb": ")") + c.name + R"(.vdb" } } ] } })",
                                           dir, "meaning.json");
        try {
            buildSimulation(scene);
            ADD_FAILURE() << "accepted";
        } catch (const ValueError& e) {
            const std::string what = e.what();
            for (const std::string& needle : {std::string("meaning.json: effects.colliders[0].sdf.vdb"),
                                              std::string(c.name) + ".vdb", std::string(c.says)})
                EXPECT_NE(what.find(needle), std::string::npos) << needle << "\n" << what;
        }
    }
    // The same ball with its sign the right way round is a collider.
    writeVdb(dir + "/right.vdb", {grid(0.03f, -0.01f, 0.01f)});
    EXPECT_NO_THROW(buildSimulation(parseScene(R"({ "cloth": { "rectangle": { "columns": 3, "rows": 3 } },
        "effects": { "colliders": [ { "sdf": { "vdb": "right.vdb" } } ] } })", dir, "right.json")));
}

TEST(BuildSimulation, RefusesAClothSoFarFromTheOriginThatFloatsCannotHoldIt)
{
    // 1e5 m out, floats are 7.8 mm apart: more than the 5 mm contact thickness itself.
    const auto sceneAt = [](const std::string& x) {
        return parseScene(R"({ "cloth": { "rectangle": { "columns": 11, "rows": 11, "center": [)" + x + R"(, 1, 0] } },
            "effects": { "gravity": {}, "stretch": {},
                         "colliders": [ { "sdf": { "plane": {} } } ] } })",
                          "", "far.json");
    };
    try {
        buildSimulation(sceneAt("1e5"));
        ADD_FAILURE() << "accepted a cloth 1e5 m out";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("far.json: cloth: the cloth reaches 1e+05 m from the origin, where 32-bit "
                                             "float positions are 7.81 mm apart: more than 1/16 of a collider's "
                                             "contact thickness (5 mm)"),
                  std::string::npos)
            << e.what();
    }
    // 1 km out they are 0.06 mm apart: a scene there is fine.
    EXPECT_NO_THROW(buildSimulation(sceneAt("1000")));
}

TEST(BuildSimulation, MeshClothIsTransformedAndItsPinsAreChecked)
{
    const std::string meshPath = test::sourceDir() + "/data/meshes/uv-sphere.obj";
    const std::string base = std::string(R"({ "cloth": { "mesh": { "path": ")") + meshPath +
                             R"(", "transform": { "translate": [0, 2, 0], "scale": 0.5 } } },)";
    const SceneDesc ok = parseScene(base + R"( "effects": { "gravity": {}, "stretch": {}, "bending": {},
        "pins": [ { "vertices": [0, 1985] } ] } })", "", "mesh.json");
    const Simulation sim = buildSimulation(ok);
    EXPECT_EQ(effectNames(sim), (std::vector<std::string>{"gravity", "stretch", "bending", "pins", "strain_limit"}));
    const ClothModel& m = sim.solver->model();
    ASSERT_EQ(m.vertexCount(), 1986u);
    EXPECT_EQ(m.gridRows, 0);
    // Scale 0.5 then translate: a sphere of radius 0.25 about (0, 2, 0).
    for (const Vec3f& p : sim.state.x) EXPECT_NEAR(length(p - Vec3f{0.f, 2.f, 0.f}), 0.25f, 1e-5f);
    EXPECT_EQ(m.invMass[0], 0.f);
    EXPECT_EQ(m.invMass[1985], 0.f);
    EXPECT_GT(m.invMass[1], 0.f);

    const SceneDesc bad = parseScene(base + R"( "effects": { "pins": [ { "vertices": [3] },
        { "vertices": [0, 1986] } ] } })", "", "mesh.json");
    try {
        buildSimulation(bad);
        FAIL() << "vertex 1986 of a 1986-vertex mesh was accepted";
    } catch (const ValueError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("mesh.json: effects.pins[1].vertices[1]"), std::string::npos) << what;
        EXPECT_NE(what.find("1986"), std::string::npos) << what;
    }
    const SceneDesc badKin = parseScene(base + R"( "effects": { "kinematic_pins": [ { "vertices": [7000],
        "keys": [ { "time": 0 } ] } ] } })", "", "mesh.json");
    try {
        buildSimulation(badKin);
        FAIL() << "vertex 7000 was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("effects.kinematic_pins[0].vertices[0]"), std::string::npos) << e.what();
    }
}

// ---- physics -----------------------------------------------------------------------------

namespace {

struct DrapeResult {
    float worstPhi = INFINITY;  ///< min over the run and all vertices of the sphere's phi, m
    float finalPhi = INFINITY;  ///< the same at the end
    float lowest = INFINITY;    ///< min vertex y at the end (the floor plane is y = 0), m
    float maxSpeed = 0.f;       ///< at the end, m/s
    float contactSpeed = 0.f;   ///< max speed of the vertices touching the sphere at the end
    double peakKinetic = 0.0, finalKinetic = 0.0; ///< J
};

DrapeResult runDrape(const SceneDesc& scene, double seconds)
{
    const SphereColliderDesc& sphere = std::get<SphereColliderDesc>(scene.effects.colliders.at(0).shape);
    const float thickness = scene.effects.colliders[0].settings.detect.thickness;
    const SphereSdf sdf(sphere.centerM, sphere.radiusM);
    Simulation sim = buildSimulation(scene);
    const std::vector<float>& mass = sim.solver->model().mass;
    const int frames = int(std::lround(seconds * scene.frameRateHz));
    DrapeResult r;
    for (int f = 0; f < frames; ++f) {
        sim.solver->step(sim.state, sim.frameDt);
        double ke = 0.0;
        for (std::size_t i = 0; i < sim.state.x.size(); ++i) {
            r.worstPhi = std::min(r.worstPhi, sdf.wsValue(sim.state.x[i]));
            ke += 0.5 * mass[i] * lengthSq(sim.state.v[i]);
        }
        r.peakKinetic = std::max(r.peakKinetic, ke);
        r.finalKinetic = ke;
    }
    EXPECT_TRUE(allFinite(sim.state));
    for (std::size_t i = 0; i < sim.state.x.size(); ++i) {
        const float phi = sdf.wsValue(sim.state.x[i]);
        r.finalPhi = std::min(r.finalPhi, phi);
        r.lowest = std::min(r.lowest, sim.state.x[i].y);
        if (phi < 2.f * thickness) r.contactSpeed = std::max(r.contactSpeed, length(sim.state.v[i]));
    }
    r.maxSpeed = maxSpeed(sim.state);
    return r;
}

} // namespace

TEST(BuildSimulation, DrapeOnASphereComesToRestWithoutSinkingIn)
{
    const std::string json = readText(scenePath("drape-sphere.json"));
    const SceneDesc shipped = parseScene(json, "", "drape-sphere.json");
    // The shipped scene damps at 0.1 1/s, so its free-hanging corners still sway after 2 s; the
    // same scene at 3 1/s comes to rest by 5 s (the character suite's bound: 1 cm/s).
    const SceneDesc damped = parseScene(replaced(json, R"("coefficient": 0.1)", R"("coefficient": 3.0)"), "",
                                        "drape-sphere-damped.json");
    ASSERT_EQ(damped.effects.damping->coefficientPerS, 3.f);
    const float radius = std::get<SphereColliderDesc>(shipped.effects.colliders.at(0).shape).radiusM;
    const float thickness = shipped.effects.colliders[0].settings.detect.thickness;
    const float tol = 0.01f * radius;

    const DrapeResult a = runDrape(shipped, 2.0), b = runDrape(damped, 5.0);
    for (const auto& [name, r] : {std::pair<const char*, const DrapeResult&>("shipped, 2 s", a),
                                  std::pair<const char*, const DrapeResult&>("damping 3 1/s, 5 s", b)}) {
        SCOPED_TRACE(name);
        std::printf("drape-sphere (%s): max speed %.3g m/s (touching the sphere %.3g m/s), kinetic energy "
                    "%.3g J (peak %.3g J), min phi %.5g m at the end, %.5g m over the run (thickness %.3g m, "
                    "R %.3g m), lowest y %.3g m\n",
                    name, r.maxSpeed, r.contactSpeed, r.finalKinetic, r.peakKinetic, r.finalPhi, r.worstPhi,
                    thickness, radius, r.lowest);
        // The cloth lies on the sphere: some vertex touches it ...
        EXPECT_LT(r.finalPhi, 2.f * thickness);
        // ... none sinks in by more than 1% of the radius beyond the contact distance, ever ...
        EXPECT_GE(r.worstPhi, thickness - tol);
        EXPECT_GE(r.worstPhi, -tol);
        // ... nor through the floor plane.
        EXPECT_GE(r.lowest, -tol);
        // Most of the fall's kinetic energy is gone.
        EXPECT_LT(r.finalKinetic, 0.01 * r.peakKinetic);
    }
    // The damped drape has come to rest.
    EXPECT_LT(b.maxSpeed, 0.01f);
    EXPECT_LT(b.contactSpeed, 0.01f);
}

TEST(BuildSimulation, HangingClothKeepsItsPinsToTheBit)
{
    const SceneDesc scene = loadScene(scenePath("hang.json"));
    Simulation sim = buildSimulation(scene);
    const std::vector<std::uint32_t> pins = scene.effects.pins.at(0).vertices;
    ASSERT_EQ(pins, (std::vector<std::uint32_t>{420, 440}));
    std::vector<Vec3f> start;
    for (std::uint32_t v : pins) start.push_back(sim.state.x[v]);
    const Vec3f middle0 = sim.state.x[430]; // the middle of the top edge, between the pins
    for (int f = 0; f < 100; ++f) {
        sim.solver->step(sim.state, sim.frameDt);
        for (std::size_t k = 0; k < pins.size(); ++k)
            ASSERT_EQ(std::memcmp(&sim.state.x[pins[k]], &start[k], sizeof(Vec3f)), 0) << "frame " << f;
    }
    ASSERT_TRUE(allFinite(sim.state));
    // The cloth already hangs at full length from its corners, so (nearly inextensible) it can
    // only sag a little: gravity pulled the top edge down between the pins, by less than the
    // 2 cm that would stretch the top edge by 0.1 %, and nothing moved far.
    float highest = -INFINITY, moved = 0.f;
    for (std::size_t i = 0; i < sim.state.x.size(); ++i) {
        highest = std::max(highest, sim.state.x[i].y);
        moved = std::max(moved, length(sim.state.x[i] - sim.solver->model().rest.positions[i]));
    }
    std::printf("hang after 1 s: top-edge middle sagged %.4f m, largest displacement %.4f m\n",
                middle0.y - sim.state.x[430].y, moved);
    EXPECT_LT(sim.state.x[430].y, middle0.y);
    EXPECT_GT(sim.state.x[430].y, middle0.y - 0.02f);
    EXPECT_LT(moved, 0.1f);
    EXPECT_LE(highest, start[0].y + 1e-3f);
}

namespace {

/// Kinetic + gravitational potential energy, the potential measured from `datumY`.
double energy(const ClothModel& m, const ClothState& s, double g, double datumY)
{
    double e = 0.0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!(m.invMass[i] > 0.f)) continue;
        e += 0.5 * m.mass[i] * lengthSq(s.v[i]) + m.mass[i] * g * (s.x[i].y - datumY);
    }
    return e;
}

} // namespace

TEST(BuildSimulation, UndampedSwingingClothDoesNotGainEnergy)
{
    // A horizontal 1 m cloth held along one edge swings down like a pendulum with no damping:
    // XPBD stretch and bending only ever dissipate, so the energy (measured from the lowest
    // level the cloth can reach, 1 m below the held edge) must not grow.
    const SceneDesc scene = parseScene(R"({
        "cloth": { "rectangle": { "columns": 21, "rows": 21, "center": [0, 2, 0] } },
        "effects": { "gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "pins": [ { "grid_row": 0 } ] }
    })", "", "swing.json");
    Simulation sim = buildSimulation(scene);
    const ClothModel& m = sim.solver->model();
    const double g = 9.81, datum = 2.0 - 1.0;
    const double e0 = energy(m, sim.state, g, datum);
    double eMax = e0, eMin = e0, kMax = 0.0;
    for (int step = 0; step < 1000; ++step) {
        sim.solver->step(sim.state, sim.frameDt);
        const double e = energy(m, sim.state, g, datum);
        eMax = std::max(eMax, e);
        eMin = std::min(eMin, e);
        double k = 0.0;
        for (std::size_t i = 0; i < m.vertexCount(); ++i) k += 0.5 * double(m.mass[i]) * double(lengthSq(sim.state.v[i]));
        kMax = std::max(kMax, k);
    }
    ASSERT_TRUE(allFinite(sim.state));
    const double eEnd = energy(m, sim.state, g, datum);
    std::printf("undamped swing over 1000 steps: E0 %.6g J, max %.6g J (%+.3f%%), min %.6g J, end %.6g J, kinetic max "
                "%.6g J\n", e0, eMax, 100.0 * (eMax - e0) / e0, eMin, eEnd, kMax);
    EXPECT_GT(e0, 0.0);
    EXPECT_LE(eMax, 1.01 * e0);
    // It did swing: at some point a good part of the potential energy had turned into motion.
    EXPECT_GT(kMax, 0.3 * e0);
}

namespace {

std::vector<Vec3f> dragPlaneAt(int threads, int frames)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    tbb::task_arena arena(threads);
    std::vector<Vec3f> x;
    arena.execute([&] {
        Simulation sim = buildSimulation(loadScene(scenePath("drag-plane.json")));
        for (int f = 0; f < frames; ++f) sim.solver->step(sim.state, sim.frameDt);
        x = sim.state.x;
    });
    return x;
}

} // namespace

TEST(BuildSimulation, DragPlaneIsBitwiseIdenticalAtAnyThreadCount)
{
    const std::vector<Vec3f> one = dragPlaneAt(1, 50);
    ASSERT_EQ(one.size(), 21u * 21u);
    // The dragged row moved 0.5 m/s x 0.5 s.
    EXPECT_NEAR(one[10].x - (-0.5f + 0.5f), 0.25f, 1e-4f);
    for (const int threads : {2, 8}) {
        const std::vector<Vec3f> other = dragPlaneAt(threads, 50);
        ASSERT_EQ(other.size(), one.size());
        EXPECT_EQ(std::memcmp(one.data(), other.data(), one.size() * sizeof(Vec3f)), 0) << threads << " threads";
    }
}

TEST(BuildSimulation, FlagInTheWindStaysFiniteAndIsBlownDownwind)
{
    // flag-wind.json against the same scene without wind: the wind (8 m/s along +x, 1 m/s
    // across) holds the flag out and pushes it along +z.
    const std::string json = readText(scenePath("flag-wind.json"));
    const SceneDesc withWind = parseScene(json, test::sourceDir() + "/data/scenes", "flag-wind.json");
    std::string noWindJson = replaced(json, R"("wind": { "velocity": [8, 0, 1], "drag": 1.0, "lift": 0.3, "air_density": 1.2 },)", "");
    const SceneDesc calm = parseScene(noWindJson, test::sourceDir() + "/data/scenes", "calm.json");
    ASSERT_FALSE(calm.effects.wind);
    auto run = [](const SceneDesc& s) {
        Simulation sim = buildSimulation(s);
        for (int f = 0; f < 100; ++f) sim.solver->step(sim.state, sim.frameDt);
        EXPECT_TRUE(allFinite(sim.state));
        double mx = 0, mz = 0;
        for (const Vec3f& p : sim.state.x) {
            mx += p.x;
            mz += p.z;
        }
        return std::pair<double, double>(mx / sim.state.x.size(), mz / sim.state.x.size());
    };
    const auto w = run(withWind), c = run(calm);
    std::printf("flag after 1 s: mean x %.3f m, mean z %.3f m with wind; %.3f m, %.3f m without\n", w.first,
                w.second, c.first, c.second);
    EXPECT_GT(w.second, c.second + 0.01);
}

// ---- sampled colliders ("sdf.sample") and unions ------------------------------------------------

namespace {

std::string onePlate(const std::string& sdf, const std::string& colliderExtra = "")
{
    return R"({ "frames": 1, "cloth": { "rectangle": { "columns": 3, "rows": 3 } },
        "effects": { "colliders": [ { "sdf": )" + sdf + colliderExtra + R"( } ] } })";
}

} // namespace

TEST(BuildSimulation, SampledBoxIsAGridOfTheExactShape)
{
    const float voxel = 0.004f;
    const SceneDesc scene = parseScene(onePlate(R"({ "box": { "half_extents": [0.3, 0.002, 0.3] },
        "sample": { "voxel_size": 0.004, "exterior_voxels": 4 } })"), "", "t.json");
    const SdfPtr sdf = buildColliderSdf(scene, 0);
    const auto* vdb = dynamic_cast<const VdbSdf*>(sdf.get());
    ASSERT_NE(vdb, nullptr) << sdf->describe();
    EXPECT_NEAR(vdb->voxelSize(), voxel, 1e-7);
    const BoxSdf exact({0.f, 0.f, 0.f}, {0.3f, 0.002f, 0.3f});
    // The band (4 voxels outside) covers the whole top face: above the plate's middle the grid
    // reads the exact distance (a linear field there, which trilinear reproduces).
    for (float y : {0.003f, 0.006f, 0.01f}) {
        for (float x : {-0.2f, 0.f, 0.1234f}) {
            const Vec3f p{x, y, 0.05f};
            EXPECT_NEAR(sdf->wsValue(p), exact.wsValue(p), 1e-5f) << x << " " << y;
        }
    }
    // A plate half a voxel thick is still solid at its middle plane in the grid (voxel centres
    // at index * voxel: y = 0 is one), and beyond the band the value saturates at +band.
    EXPECT_LT(sdf->wsValue({0.f, 0.f, 0.f}), 0.f);
    EXPECT_NEAR(sdf->wsValue({0.f, 0.1f, 0.f}), 4.f * voxel, 1e-6f);
    // Build uses the same grid: the collider's Sdf is a VdbSdf too, labelled as sampled.
    const Simulation sim = buildSimulation(scene);
    ASSERT_EQ(sim.colliders.size(), 1u);
    EXPECT_NE(dynamic_cast<const VdbSdf*>(&sim.colliders[0]->sdf()), nullptr);
    EXPECT_EQ(sim.colliders[0]->settings().label, "sampled box");
}

TEST(BuildSimulation, SampledPlaneNeedsARegion)
{
    const SceneDesc unbounded = parseScene(onePlate(R"({ "plane": {}, "sample": { "voxel_size": 0.01 } })"), "", "t.json");
    try {
        buildSimulation(unbounded);
        FAIL() << "an unbounded shape was sampled";
    } catch (const ValueError& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind("t.json: effects.colliders[0].sdf.sample: ", 0), 0u) << msg;
        EXPECT_NE(msg.find("unbounded"), std::string::npos) << msg;
        EXPECT_NE(msg.find("region"), std::string::npos) << msg;
    }
    const SceneDesc bounded = parseScene(onePlate(R"({ "plane": {}, "sample": { "voxel_size": 0.01,
        "region": { "min": [-0.5, -0.1, -0.5], "max": [0.5, 0.1, 0.5] } } })"), "", "t.json");
    const SdfPtr sdf = buildColliderSdf(bounded, 0);
    EXPECT_NEAR(sdf->wsValue({0.1f, 0.015f, -0.2f}), 0.015f, 1e-5f);
    EXPECT_NEAR(sdf->wsValue({0.1f, -0.015f, -0.2f}), -0.015f, 1e-5f);
}

TEST(BuildSimulation, UnionIsTheClosestOfItsMembersAndSamplesIntoOneGrid)
{
    const std::string two = R"({ "union": [ { "sphere": { "center": [-0.1, 0, 0], "radius": 0.095 } },
                                            { "sphere": { "center": [0.1, 0, 0], "radius": 0.095 } } ] })";
    const SceneDesc exactScene = parseScene(onePlate(two), "", "t.json");
    const SdfPtr u = buildColliderSdf(exactScene, 0);
    const SphereSdf a({-0.1f, 0.f, 0.f}, 0.095f), b({0.1f, 0.f, 0.f}, 0.095f);
    for (const Vec3f& p : {Vec3f{-0.3f, 0.01f, 0.f}, Vec3f{0.f, 0.f, 0.f}, Vec3f{0.05f, 0.2f, 0.1f}, Vec3f{-0.1f, 0.f, 0.f}}) {
        Vec3f g, ga, gb;
        const float v = u->wsValueAndGradient(p, &g);
        const float va = a.wsValueAndGradient(p, &ga), vb = b.wsValueAndGradient(p, &gb);
        EXPECT_FLOAT_EQ(v, std::min(va, vb));
        const Vec3f gm = va <= vb ? ga : gb;
        EXPECT_FLOAT_EQ(g.x, gm.x);
        EXPECT_FLOAT_EQ(g.y, gm.y);
    }
    const BBox3f box = u->wsBounds();
    EXPECT_NEAR(box.min.x, -0.195f, 1e-6f);
    EXPECT_NEAR(box.max.x, 0.195f, 1e-6f);
    // Sampled at 4 mm the 1 cm gap between them is 2.5 voxels: one field holds both surfaces,
    // and midway (read C1, triquadratic: the collider's interpolation key applies) its gradient
    // along x cancels on the medial plane.
    std::string sampled = two;
    sampled.insert(sampled.rfind('}'), R"(, "sample": { "voxel_size": 0.004 } )");
    const SdfPtr grid =
        buildColliderSdf(parseScene(onePlate(sampled, R"(, "interpolation": "triquadratic")"), "", "t.json"), 0);
    ASSERT_NE(dynamic_cast<const VdbSdf*>(grid.get()), nullptr);
    Vec3f g;
    const float mid = grid->wsValueAndGradient({0.f, 0.f, 0.f}, &g);
    EXPECT_NEAR(mid, 0.005f, 0.002f);
    EXPECT_NEAR(g.x, 0.f, 1e-4f);
    EXPECT_LT(grid->wsValue({-0.1f, 0.f, 0.f}), 0.f);
    EXPECT_LT(grid->wsValue({0.1f, 0.f, 0.f}), 0.f);
}

TEST(BuildSimulation, ClothDroppedOnASampledPlateOneVoxelThickRestsOnIt)
{
    // A 4 mm plate sampled at 4 mm voxels, a 0.5 m cloth dropped from 5 cm: after 1 s it lies
    // on the plate, above its top less the bound (thickness + half a voxel), never through it.
    const SceneDesc scene = parseScene(R"({ "frames": 100, "substeps": 5,
        "cloth": { "rectangle": { "width": 0.5, "height": 0.5, "columns": 11, "rows": 11, "center": [0, 0.05, 0] } },
        "material": { "thickness": 0.005, "damping": 1 },
        "effects": { "gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "damping": {},
          "colliders": [ { "sdf": { "box": { "half_extents": [0.5, 0.002, 0.5] }, "sample": { "voxel_size": 0.004 } } } ] } })",
                                       "", "t.json");
    Simulation sim = buildSimulation(scene);
    for (int f = 0; f < 100; ++f) sim.solver->step(sim.state, sim.frameDt);
    ASSERT_TRUE(allFinite(sim.state));
    const BoxSdf exact({0.f, 0.f, 0.f}, {0.5f, 0.002f, 0.5f});
    for (const Vec3f& x : sim.state.x) {
        EXPECT_GT(x.y, 0.002f) << "through or into the plate";
        EXPECT_LT(x.y, 0.002f + 0.005f + 0.002f) << "not resting on it";
    }
    EXPECT_LT(maxSpeed(sim.state), 0.05f);
}
