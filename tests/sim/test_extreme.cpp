// Hard cases the solver must survive: degenerate mesh cloths (tests/cloth/
// degenerate_meshes.h, stepped with the effects buildSimulation would build) and extreme
// parameters from scene JSON (a vertex 1e4 times heavier than the rest through
// material.point_masses, zero compliance, compliance 1 m/N, dt 0.04 s in one substep), each on a
// cloth hanging from its corners and on one draped over a sphere. The physics asserted, for
// every run: positions and velocities stay finite, pinned vertices stay at their rest position
// to the bit, and the energy (kinetic + gravitational, measureFrame) of these damped runs never
// rises more than 1% of M g H (H: the cloth's largest rest extent, the height it can fall
// through; a horizontal cloth has no bounding-box height) above its value at the start (kinetic
// + gravitational + elastic can only fall, and elastic >= 0), and its peak over the last third
// of the run is not above its peak over the middle third by more than that (the motion decays
// instead of growing; within a third, elastic energy may turn back into motion). Per case: a
// zero-compliance cloth stretches its edges less than 1% on average after the first 0.5 s, the
// heavy vertex hangs lowest without any edge stretching 50%, and a drape's true-surface
// penetration of the exact sphere (measurePenetration) stays within thickness + 1% of the radius.
// Numbers per run are printed: build-degen/tests/sim/test_extreme.
#include "cloth/degenerate_meshes.h"
#include "util/test_paths.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/damping.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/sim/penetration.h>
#include <sdfcloth/sim/pins.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

using namespace sdfcloth;
namespace fs = std::filesystem;

namespace {

constexpr float kG = 9.81f;
// The drape's sphere (and the cloths start 0.5 m above its centre, 1 m wide).
const Vec3f kSphereCenter{0.f, 0.5f, 0.f};
constexpr float kSphereRadius = 0.3f;
constexpr float kThickness = 0.005f; // m, material.thickness default

struct Checks {
    double transientS = 0.5;          ///< s: mean strain is measured after this (the fall)
    bool zeroCompliance = false;      ///< mean edge strain < 1% after the transient
    std::uint32_t heavyVertex = ~0u;  ///< must end lowest, max strain < 50%
    const Sdf* sphere = nullptr;      ///< penetration <= thickness + 1% radius every frame
    bool penetration = true;          ///< assert the penetration bound (else only print it)
    bool growth = true;               ///< assert the last third's energy <= the middle third's
};

struct RunResult {
    std::vector<Vec3f> x, v;
    double energyStart = 0.0;
    double maxEnergyAfterStart = -1e300;
    double maxEnergyMiddleThird = -1e300, maxEnergyLastThird = -1e300; ///< frames (T/3, 2T/3], (2T/3, T]
    double mgh = 0.0;
    double maxMeanStrain = 0.0; ///< after the transient
    double maxStrain = 0.0;     ///< any edge, any frame
    float maxPenetration = 0.f; ///< m, true surface, over all frames
};

/// Mean over edges of the stretch max(0, |x_a - x_b| / rest - 1) (compression is where a cloth
/// that cannot stretch folds or wrinkles, not a constraint failing), and the largest |strain|.
double meanAndMaxStrain(const ClothModel& m, const ClothState& s, double* maxOut)
{
    double sum = 0.0, mx = 0.0;
    std::size_t n = 0;
    for (const Edge& e : m.edges) {
        const float rest = length(m.rest.positions[e[0]] - m.rest.positions[e[1]]);
        if (!(rest > 1e-6f)) continue; // zero-length edges have no strain to speak of
        const double strain = double(length(s.x[e[0]] - s.x[e[1]])) / rest - 1.0;
        sum += std::max(strain, 0.0);
        mx = std::max(mx, std::fabs(strain));
        ++n;
    }
    *maxOut = mx;
    return n ? sum / double(n) : 0.0;
}

/// Steps `frames` frames of dt, asserting finiteness and pins every frame and collecting the rest.
RunResult run(Solver& solver, ClothState& s, float dt, int frames, const std::vector<std::uint32_t>& pins,
              const Checks& checks, const std::string& name)
{
    SCOPED_TRACE(name);
    const ClothModel& m = solver.model();
    const Vec3f gravity{0.f, -kG, 0.f};
    RunResult r;
    double mass = 0.0;
    for (float v : m.mass) mass += v;
    const Vec3f ext = m.rest.bounds().extent();
    r.mgh = mass * kG * std::max({ext.x, ext.y, ext.z});
    const FrameMetrics f0 = measureFrame(m, s, gravity);
    r.energyStart = f0.kineticEnergy + f0.potentialEnergy;
    const int transientFrame = int(std::lround(checks.transientS / dt));
    for (int f = 1; f <= frames; ++f) {
        solver.step(s, dt);
        const FrameMetrics fm = measureFrame(m, s, gravity);
        if (fm.nonFinite) {
            ADD_FAILURE() << "frame " << f << ": vertex " << fm.firstBadVertex << " not finite";
            return r;
        }
        for (std::uint32_t p : pins)
            if (std::memcmp(&s.x[p], &m.rest.positions[p], sizeof(Vec3f)) != 0) {
                ADD_FAILURE() << "frame " << f << ": pinned vertex " << p << " moved";
                return r;
            }
        const double e = fm.kineticEnergy + fm.potentialEnergy;
        r.maxEnergyAfterStart = std::max(r.maxEnergyAfterStart, e);
        if (3 * f > frames && 3 * f <= 2 * frames) r.maxEnergyMiddleThird = std::max(r.maxEnergyMiddleThird, e);
        if (3 * f > 2 * frames) r.maxEnergyLastThird = std::max(r.maxEnergyLastThird, e);
        double mx = 0.0;
        const double mean = meanAndMaxStrain(m, s, &mx);
        r.maxStrain = std::max(r.maxStrain, mx);
        if (f > transientFrame) r.maxMeanStrain = std::max(r.maxMeanStrain, mean);
        if (checks.sphere)
            r.maxPenetration = std::max(r.maxPenetration, measurePenetration(*checks.sphere, m, s, 4).maxPenetration);
    }
    r.x = s.x;
    r.v = s.v;

    const double tol = 0.01 * r.mgh;
    EXPECT_LE(r.maxEnergyAfterStart, r.energyStart + tol) << "energy rose above the start";
    if (checks.growth)
        EXPECT_LE(r.maxEnergyLastThird, r.maxEnergyMiddleThird + tol) << "the motion grows after the transient";
    if (checks.zeroCompliance) EXPECT_LT(r.maxMeanStrain, 0.01) << "inextensible cloth stretched";
    if (checks.heavyVertex != ~0u) {
        EXPECT_LT(r.maxStrain, 0.5) << "an edge stretched by half";
        for (std::size_t i = 0; i < s.x.size(); ++i)
            if (i != checks.heavyVertex) EXPECT_LT(s.x[checks.heavyVertex].y, s.x[i].y) << "vertex " << i;
    }
    if (checks.sphere && checks.penetration) EXPECT_LE(r.maxPenetration, kThickness + 0.01f * kSphereRadius) << "sank into the sphere";
    std::printf("%-28s E0 %.4g J, max after %.4g J, max 2nd third %.4g J, 3rd %.4g J (tol %.3g J), mean strain %.4f, "
                "max strain %.3f, penetration %.4f m\n",
                name.c_str(), r.energyStart, r.maxEnergyAfterStart, r.maxEnergyMiddleThird, r.maxEnergyLastThird, tol, r.maxMeanStrain, r.maxStrain, double(r.maxPenetration));
    return r;
}

// --- Degenerate meshes, effects as buildSimulation orders them --------------------------------

struct MeshRun {
    std::unique_ptr<Solver> solver;
    ClothState state;
    std::shared_ptr<SphereSdf> sphere;
};

MeshRun buildMeshRun(const test::DegenerateMesh& d, bool drape)
{
    ClothModel model = makeClothModel(d.mesh, 0.1f);
    std::vector<std::unique_ptr<Effect>> fx;
    fx.push_back(makeGravityEffect({0.f, -kG, 0.f}));
    fx.push_back(makeStretchEffect(model, 1e-8f));
    fx.push_back(makeBendingEffect(model, 1e-2f, BendingModel::Dihedral));
    MeshRun r;
    if (drape) {
        r.sphere = std::make_shared<SphereSdf>(kSphereCenter, kSphereRadius);
        fx.push_back(makeColliderEffect(model, r.sphere, ColliderSettings{}));
    } else {
        fx.push_back(makePinEffect(model, d.pins));
    }
    // A coarse cloth at the default bending compliance is springy: on the sphere it rebounds,
    // and 2 1/s lets the run settle within its 1.5 s (see the report on the clean grid).
    fx.push_back(makeDampingEffect(drape ? 2.f : 0.5f));
    r.solver = std::make_unique<Solver>(std::move(model), std::move(fx), SolverSettings{5});
    r.state = makeRestState(r.solver->model());
    return r;
}

} // namespace

std::vector<test::DegenerateMesh> meshesAndCleanGrid()
{
    std::vector<test::DegenerateMesh> all = test::allDegenerateMeshes();
    all.insert(all.begin(), {"clean grid", test::degenerateBaseGrid(), test::gridCorners()});
    return all;
}

TEST(ExtremeDegenerate, HangingFromCornersStaysFiniteAndPinned)
{
    for (const test::DegenerateMesh& d : meshesAndCleanGrid()) {
        MeshRun r = buildMeshRun(d, false);
        run(*r.solver, r.state, 0.01f, 300, d.pins, Checks{}, "hang " + d.name);
    }
}

TEST(ExtremeDegenerate, DrapedOverASphereDoesNotSinkIn)
{
    for (const test::DegenerateMesh& d : meshesAndCleanGrid()) {
        MeshRun r = buildMeshRun(d, true);
        Checks c;
        c.sphere = r.sphere.get();
        run(*r.solver, r.state, 0.01f, 150, {}, c, "drape " + d.name);
    }
}

TEST(ExtremeDegenerate, ExplainSaysWhatWasDropped)
{
    MeshRun r = buildMeshRun(test::everythingMesh(), false);
    const std::string text = r.solver->explain();
    EXPECT_NE(text.find("degenerate cloth: 3 zero-area triangles (1 with a repeated index), 1 unused vertex, 2 masses "
                        "raised to the floor"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("1 zero-length edge, 33 degenerate hinges dropped"), std::string::npos) << text;
    MeshRun clean = buildMeshRun({"grid", test::degenerateBaseGrid(), test::gridCorners()}, false);
    EXPECT_EQ(clean.solver->explain().find("degenerate cloth"), std::string::npos);
}

TEST(ExtremeDegenerate, MeshFileSceneBuildsAndRuns)
{
    // Through cloth.mesh as the CLI reads it (loadMesh welds bitwise-identical vertices, so the
    // coincident copy is joined to its original; the zero-area triangles stay).
    const fs::path dir = fs::temp_directory_path() / ("sdfcloth-extreme-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    saveMeshObj((dir / "everything.obj").string(), test::everythingMesh().mesh);
    const SceneDesc scene = parseScene(R"({
        "cloth": { "mesh": { "path": "everything.obj" } },
        "effects": { "gravity": {}, "stretch": {}, "bending": {}, "damping": { "coefficient": 0.5 },
                     "pins": [ { "vertices": [0, 8, 72, 80] } ] }
    })", dir.string(), "everything.json");
    Simulation sim = buildSimulation(scene);
    EXPECT_NE(sim.solver->explain().find("degenerate cloth: "), std::string::npos) << sim.solver->explain();
    run(*sim.solver, sim.state, sim.frameDt, 100, {0, 8, 72, 80}, Checks{}, "scene everything.obj");
    fs::remove_all(dir);
}

// --- Extreme parameters, from scene JSON -------------------------------------------------------

namespace {

constexpr int kSide = 15; // vertices per side
constexpr std::uint32_t kCenter = (kSide / 2) * kSide + kSide / 2;
const std::vector<std::uint32_t> kCorners{kSide * (kSide - 1), kSide * kSide - 1}; // top row's ends
constexpr std::uint32_t kBottomCenter = kSide / 2; // row 0, the lowest of the hanging cloth

/// A 1 m, 15 x 15 cloth at y = 1: hanging from its four corners, or falling onto the sphere.
/// `material` and `top` are spliced in (extra material keys; extra top-level keys).
std::string sceneJson(bool drape, const std::string& material, const std::string& top = "")
{
    // Hanging: vertical (normal +z), from its two top corners, as data/scenes/hang.json. (A
    // horizontal cloth held at four corners cannot sag without stretching.)
    const char* cloth = drape ? R"("cloth": { "rectangle": { "columns": 15, "rows": 15, "center": [0, 1, 0] } },)"
                              : R"("cloth": { "rectangle": { "columns": 15, "rows": 15, "center": [0, 1.5, 0],
                                                              "u_axis": [1, 0, 0], "v_axis": [0, 1, 0] } },)";
    std::string s = R"({ "frames": 1, )" + top + cloth + R"(
        "material": { "damping": 0.5 )" + material + R"( },
        "effects": { "gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "damping": {}, )";
    if (drape) s += R"("colliders": [ { "sdf": { "sphere": { "center": [0, 0.5, 0], "radius": 0.3 } } } ] } })";
    else s += R"("pins": [ { "vertices": [210, 224] } ] } })";
    return s;
}
RunResult runScene(const std::string& json, bool drape, Checks checks, float seconds, const std::string& name)
{
    const SceneDesc scene = parseScene(json, "", name + ".json");
    Simulation sim = buildSimulation(scene);
    SphereSdf sphere(kSphereCenter, kSphereRadius);
    if (drape) checks.sphere = &sphere;
    const int frames = int(std::lround(seconds / sim.frameDt));
    return run(*sim.solver, sim.state, sim.frameDt, frames, drape ? std::vector<std::uint32_t>{} : kCorners, checks,
               name);
}

/// The mean lumped mass of the 15 x 15 cloth at density 0.1 kg/m^2, kg.
float meanVertexMass() { return 0.1f * 1.f / float(kSide * kSide); }

/// 1e4 times the mean vertex mass added to `vertex`.
std::string heavyMaterial(std::uint32_t vertex)
{
    char buf[128];
    std::snprintf(buf, sizeof buf, R"(, "point_masses": [ { "vertices": [%u], "mass": %.9g } ])", vertex,
                  double(1e4f * meanVertexMass()));
    return buf;
}

} // namespace

TEST(ExtremeParameters, HeavyVertexHangsLowestWithoutTearing)
{
    const RunResult r = runScene(sceneJson(false, heavyMaterial(kBottomCenter)), false, Checks{0.5, false, kBottomCenter}, 3.f, "hang heavy");
    ASSERT_FALSE(r.x.empty());
    // The model really carries the mass: 1e4 x the mean vertex mass on top of its own.
    const SceneDesc scene = parseScene(sceneJson(false, heavyMaterial(kBottomCenter)), "", "heavy.json");
    const Simulation sim = buildSimulation(scene);
    const ClothModel plain = makeRectangleModel(*scene.cloth.rectangle, 0.1f);
    EXPECT_FLOAT_EQ(sim.solver->model().mass[kBottomCenter], plain.mass[kBottomCenter] + 1e4f * meanVertexMass());
}

TEST(ExtremeParameters, HeavyVertexDrapeDoesNotSinkIn)
{
    Checks c;
    c.heavyVertex = ~0u; // on the sphere the heavy vertex rests on top, not lowest
    runScene(sceneJson(true, heavyMaterial(kCenter)), true, c, 1.5f, "drape heavy");
}

TEST(ExtremeParameters, ZeroComplianceIsInextensible)
{
    const std::string zero = R"(, "stretch_compliance": 0, "shear_compliance": 0, "bend_compliance": 0)";
    Checks c;
    c.zeroCompliance = true;
    runScene(sceneJson(false, zero), false, c, 3.f, "hang zero compliance");
    runScene(sceneJson(true, zero), true, c, 1.5f, "drape zero compliance");
}

TEST(ExtremeParameters, VerySoftStaysFinite)
{
    const std::string soft = R"(, "stretch_compliance": 1, "shear_compliance": 1, "bend_compliance": 1)";
    runScene(sceneJson(false, soft), false, Checks{}, 3.f, "hang soft");
    runScene(sceneJson(true, soft), true, Checks{}, 1.5f, "drape soft");
}

TEST(ExtremeParameters, OneSubstepOf40Milliseconds)
{
    const std::string top = R"("frame_rate": 25, "substeps": 1,)";
    // Held by the pins' tethers: without them one iteration per 40 ms lets the cloth stretch to
    // 2.5 times its length (mean edge strain 1.47) and the motion grows (measured with one pass
    // of the Constraints phase; the four it gets now hold it without tethers too, untested).
    const RunResult r = runScene(sceneJson(false, "", top), false, Checks{}, 3.f, "hang dt 0.04");
    EXPECT_LT(r.maxStrain, 2.5);
    EXPECT_LT(r.maxMeanStrain, 0.2);
    // Draped: held on the sphere by contacts that the solver iterates with the stretch (four
    // passes of the Constraints phase at 40 ms). With one pass the cloth stretched to 18 times
    // its length (max edge strain 17.7), the sphere came 0.2 m through it and it fell off;
    // now the edges stretch at most 1.08 (measured), the sphere stays outside the cloth's
    // contact shell, and the motion decays.
    Checks drape;
    const RunResult d = runScene(sceneJson(true, "", top), true, drape, 1.5f, "drape dt 0.04");
    EXPECT_LT(d.maxStrain, 1.5);
    EXPECT_LT(d.maxMeanStrain, 0.2);
}

TEST(ExtremeParameters, HeavyDrapeIsBitwiseIdenticalAtOneAndTwoThreads)
{
    std::vector<Vec3f> x[2], v[2];
    for (int k = 0; k < 2; ++k) {
        tbb::global_control threads(tbb::global_control::max_allowed_parallelism, std::size_t(k + 1));
        const RunResult r = runScene(sceneJson(true, heavyMaterial(kCenter)), true, Checks{}, 1.f, "threads " + std::to_string(k + 1));
        x[k] = r.x;
        v[k] = r.v;
    }
    ASSERT_EQ(x[0].size(), x[1].size());
    ASSERT_FALSE(x[0].empty());
    EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), x[0].size() * sizeof(Vec3f)), 0);
    EXPECT_EQ(std::memcmp(v[0].data(), v[1].data(), v[0].size() * sizeof(Vec3f)), 0);
}

TEST(PointMassKey, ParsesSelectorsAndRefusesBadValues)
{
    const SceneDesc s = parseScene(R"({ "cloth": { "rectangle": { "columns": 3, "rows": 2 } },
        "material": { "point_masses": [ { "grid_row": 1, "mass": 0.5 }, { "vertices": [0], "mass": 2 } ] } })",
                                   "", "pm.json");
    ASSERT_EQ(s.material.pointMasses.size(), 2u);
    EXPECT_EQ(s.material.pointMasses[0].vertices, (std::vector<std::uint32_t>{3, 4, 5}));
    EXPECT_FLOAT_EQ(s.material.pointMasses[0].massKg, 0.5f);
    const Simulation sim = buildSimulation(s);
    const ClothModel plain = makeRectangleModel(*s.cloth.rectangle, 0.1f);
    EXPECT_FLOAT_EQ(sim.solver->model().mass[4], plain.mass[4] + 0.5f);
    EXPECT_FLOAT_EQ(sim.solver->model().mass[0], plain.mass[0] + 2.f);
    EXPECT_FLOAT_EQ(sim.solver->model().mass[1], plain.mass[1]);

    const auto message = [](const std::string& material) {
        try {
            parseScene(R"({ "cloth": { "rectangle": { "columns": 3, "rows": 2 } }, "material": { "point_masses": )" +
                           material + " } }",
                       "", "pm.json");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(R"([ { "vertices": [1], "mass": 0 } ])").find("pm.json: material.point_masses[0].mass: must be > 0"),
              std::string::npos)
        << message(R"([ { "vertices": [1], "mass": 0 } ])");
    EXPECT_NE(message(R"([ { "vertices": [1] } ])").find("material.point_masses[0]"), std::string::npos);
    EXPECT_NE(message(R"([ { "vertices": [6], "mass": 1 } ])").find("material.point_masses[0].vertices[0]"),
              std::string::npos);
    EXPECT_NE(message(R"([ { "mass": 1 } ])").find("material.point_masses[0]"), std::string::npos);
    EXPECT_NE(message(R"([ { "grid_row": 0, "grid_column": 0, "mass": 1 } ])").find("only one of"), std::string::npos);
    EXPECT_NE(message(R"([ { "vertices": [1], "mass": 1, "kg": 1 } ])").find("kg"), std::string::npos);
    EXPECT_NE(message(R"({ "vertices": [1] })").find("material.point_masses"), std::string::npos);

    // A mesh cloth's selection is checked once the mesh is loaded, naming the key.
    const fs::path dir = fs::temp_directory_path() / ("sdfcloth-pm-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    saveMeshObj((dir / "tri.obj").string(), test::singleTriangleMesh().mesh);
    const SceneDesc mesh = parseScene(R"({ "cloth": { "mesh": { "path": "tri.obj" } },
        "material": { "point_masses": [ { "vertices": [3], "mass": 1 } ] } })",
                                      dir.string(), "mesh.json");
    try {
        buildSimulation(mesh);
        ADD_FAILURE() << "no error for a point mass on vertex 3 of 3";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("mesh.json: material.point_masses[0].vertices[0]: vertex 3 out of range"),
                  std::string::npos)
            << e.what();
    }
    fs::remove_all(dir);
}
