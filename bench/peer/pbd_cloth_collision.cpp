// Headless timing driver for Bender et al.'s PositionBasedDynamics library (the "peer"), on the
// scene of its ClothCollisionDemo: a 50 x 50 cloth falling onto a torus and a floor, both
// analytic distance-field colliders. Written for sdfcloth from the library's public API (the
// demo's source is not used: no GUI, no DemoBase); see bench/peer/README.md for the scene's
// parameters and how to build the peer and this driver. Not part of sdfcloth's own build.
//
// Usage: pbd_cloth_collision [--steps N] [--warmup N] [--models DIR] [--quiet]
//   --steps N    time steps to time (default 200 = 1 s of simulated time at dt = 5 ms)
//   --warmup N   untimed steps first (default 0: the cloth starts in free fall, as the demo)
//   --models DIR the peer's data/models (cube.obj, torus.obj), default PBD_MODELS_DIR
// Threads: OpenMP's, i.e. OMP_NUM_THREADS.
//
// Prints machine-readable key=value lines: peer_threads, peer_steps, peer_dt_s,
// peer_ms_per_step (median), peer_ms_per_step_best, peer_ms_per_step_mean, peer_total_s,
// peer_s_per_sim_s (total wall seconds per simulated second), and a few sanity numbers about
// where the cloth ended up (peer_cloth_min_y, peer_cloth_max_y, peer_contacts).

#include "Common/Common.h"
#include "Simulation/DistanceFieldCollisionDetection.h"
#include "Simulation/Simulation.h"
#include "Simulation/SimulationModel.h"
#include "Simulation/TimeManager.h"
#include "Simulation/TimeStepController.h"
#include "Utils/IndexedFaceMesh.h"
#include "Utils/Logger.h"
#include "Utils/OBJLoader.h"
#include "Utils/Timing.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

// The library's static logger and timer tables live in the program (its demos define them in
// DemoBase.cpp); the library itself calls START_TIMING/STOP_TIMING_AVG inside every step.
INIT_LOGGING
INIT_TIMING

#ifndef PBD_MODELS_DIR
#define PBD_MODELS_DIR "data/models"
#endif

using namespace PBD;

namespace {

// The scene, as ClothCollisionDemo sets it up (values read from its source and the library's
// defaults; README.md lists them with where each comes from).
constexpr int kClothColumns = 50;
constexpr int kClothRows = 50;
constexpr Real kClothWidth = 10.0;
constexpr Real kClothHeight = 10.0;
constexpr Real kTimeStep = 0.005;    // TimeManager step (the controller splits it in 5 substeps)
constexpr Real kTolerance = 0.05;    // collision detection tolerance (contact distance)
constexpr Real kClothFriction = 0.1; // summed with each body's (torus 0.1, floor default 0.2)
constexpr Real kTorusFriction = 0.1;

// Loads an OBJ into the library's mesh types (positions and faces only: the distance-field
// objects need only the vertices, for their bounding boxes; the rigid bodies need a mesh).
bool loadObj(const std::string &path, const Vector3r &scale, VertexData &vd, Utilities::IndexedFaceMesh &mesh)
{
    std::vector<Utilities::OBJLoader::Vec3f> x, normals;
    std::vector<Utilities::OBJLoader::Vec2f> uvs;
    std::vector<Utilities::MeshFaceIndices> faces;
    const Utilities::OBJLoader::Vec3f s = {float(scale[0]), float(scale[1]), float(scale[2])};
    FILE *probe = std::fopen(path.c_str(), "rb");
    if (!probe)
        return false;
    std::fclose(probe);
    Utilities::OBJLoader::loadObj(path, &x, &faces, &normals, &uvs, s);
    if (x.empty() || faces.empty())
        return false;
    mesh.release();
    mesh.initMesh(unsigned(x.size()), unsigned(faces.size()) * 2, unsigned(faces.size()));
    vd.reserve(unsigned(x.size()));
    for (const auto &p : x)
        vd.addVertex(Vector3r(p[0], p[1], p[2]));
    for (const auto &f : faces) {
        int idx[3] = {int(f.posIndices[0]), int(f.posIndices[1]), int(f.posIndices[2])};
        mesh.addFace(idx);
    }
    mesh.buildNeighbors();
    mesh.updateNormals(vd, 0);
    mesh.updateVertexNormals(vd);
    return true;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int usage(const char *argv0)
{
    std::fprintf(stderr, "usage: %s [--steps N] [--warmup N] [--models DIR] [--quiet]\n", argv0);
    return 2;
}

} // namespace

int main(int argc, char **argv)
{
    int steps = 200;
    int warmup = 0;
    bool quiet = false;
    std::string models = PBD_MODELS_DIR;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--steps" && i + 1 < argc)
            steps = std::atoi(argv[++i]);
        else if (a == "--warmup" && i + 1 < argc)
            warmup = std::atoi(argv[++i]);
        else if (a == "--models" && i + 1 < argc)
            models = argv[++i];
        else if (a == "--quiet")
            quiet = true;
        else
            return usage(argv[0]);
    }
    if (steps < 1 || warmup < 0)
        return usage(argv[0]);
    Utilities::Timing::m_dontPrintTimes = true;

    // Simulation::getCurrent() creates the simulation, its TimeStepController (defaults: 5
    // substeps, 1 position iteration, 5 velocity iterations, first-order velocity update) and
    // sets dt = 5 ms; gravity defaults to (0, -9.81, 0).
    Simulation *sim = Simulation::getCurrent();
    SimulationModel *model = new SimulationModel();
    model->init(); // cloth method 2 (FEM PBD), bending method 2 (isometric), stiffness defaults
    sim->setModel(model);
    TimeManager::getCurrent()->setTimeStepSize(kTimeStep);

    // Cloth: 50 x 50 particles over 10 m x 10 m, horizontal at y = 4 (corner at (-5, 4, -5)),
    // every particle mass 1 kg (addRegularTriangleModel's), nothing pinned.
    model->addRegularTriangleModel(kClothColumns, kClothRows, Vector3r(-5, 4, -5),
                                   AngleAxisr(Real(M_PI * 0.5), Vector3r(1, 0, 0)).matrix(),
                                   Vector2r(kClothWidth, kClothHeight));
    model->setClothStiffness(1.0);
    model->setClothBendingStiffness(0.01);
    TriangleModel *cloth = model->getTriangleModels()[0];
    model->addClothConstraints(cloth, model->getClothSimulationMethod(), model->getClothStiffness(),
                               model->getClothStiffnessXX(), model->getClothStiffnessYY(),
                               model->getClothStiffnessXY(), model->getClothPoissonRatioXY(),
                               model->getClothPoissonRatioYX(), model->getClothNormalizeStretch(),
                               model->getClothNormalizeShear());
    model->addBendingConstraints(cloth, model->getClothBendingMethod(), model->getClothBendingStiffness());

    // Static rigid bodies: the floor (unit cube scaled 100 x 1 x 100 at y = -2.5: top at y = -2)
    // and the torus (unit torus R 1, r 0.5 scaled 2 at y = 1.5: R 2, r 1, axis +Y).
    VertexData cubeVd, torusVd;
    Utilities::IndexedFaceMesh cubeMesh, torusMesh;
    if (!loadObj(models + "/cube.obj", Vector3r::Ones(), cubeVd, cubeMesh) ||
        !loadObj(models + "/torus.obj", Vector3r::Ones(), torusVd, torusMesh)) {
        std::fprintf(stderr, "cannot read cube.obj/torus.obj in %s (give --models <PBD_ROOT>/data/models)\n",
                     models.c_str());
        return 1;
    }
    SimulationModel::RigidBodyVector &rb = model->getRigidBodies();
    rb.resize(2);
    rb[0] = new RigidBody();
    rb[0]->initBody(1.0, Vector3r(0.0, -2.5, 0.0), Quaternionr(1.0, 0.0, 0.0, 0.0), cubeVd, cubeMesh,
                    Vector3r(100.0, 1.0, 100.0));
    rb[0]->setMass(0.0);
    rb[1] = new RigidBody();
    rb[1]->initBody(1.0, Vector3r(0.0, 1.5, 0.0), Quaternionr(1.0, 0.0, 0.0, 0.0), torusVd, torusMesh,
                    Vector3r(2.0, 2.0, 2.0));
    rb[1]->setMass(0.0);
    rb[1]->setFrictionCoeff(kTorusFriction);

    // Distance-field collision detection: analytic box and torus SDFs against the cloth's
    // particles (vertex contacts only), tolerance 5 cm.
    DistanceFieldCollisionDetection cd;
    sim->getTimeStep()->setCollisionDetection(*model, &cd);
    cd.setTolerance(kTolerance);
    {
        const auto &v = rb[0]->getGeometry().getVertexDataLocal().getVertices();
        cd.addCollisionBox(0, CollisionDetection::CollisionObject::RigidBodyCollisionObjectType, v.data(),
                           unsigned(v.size()), Vector3r(100.0, 1.0, 100.0));
    }
    {
        const auto &v = rb[1]->getGeometry().getVertexDataLocal().getVertices();
        cd.addCollisionTorus(1, CollisionDetection::CollisionObject::RigidBodyCollisionObjectType, v.data(),
                             unsigned(v.size()), Vector2r(2.0, 1.0));
    }
    ParticleData &pd = model->getParticles();
    cloth->setFrictionCoeff(kClothFriction);
    cd.addCollisionObjectWithoutGeometry(0, CollisionDetection::CollisionObject::TriangleModelCollisionObjectType,
                                         &pd.getPosition(cloth->getIndexOffset()),
                                         cloth->getParticleMesh().numVertices(), true);

    TimeStep *ts = sim->getTimeStep();
    for (int i = 0; i < warmup; ++i)
        ts->step(*model);

    std::vector<double> ms;
    ms.reserve(size_t(steps));
    size_t maxContacts = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) {
        const auto a = std::chrono::steady_clock::now();
        ts->step(*model);
        const auto b = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(b - a).count());
        maxContacts = std::max(maxContacts, model->getParticleRigidBodyContactConstraints().size());
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    Real minY = REAL_MAX, maxY = -REAL_MAX;
    bool finite = true;
    for (unsigned i = 0; i < pd.size(); ++i) {
        const Vector3r &x = pd.getPosition(i);
        finite = finite && std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
        minY = std::min(minY, x[1]);
        maxY = std::max(maxY, x[1]);
    }
    double mean = 0;
    for (double v : ms)
        mean += v;
    mean /= double(ms.size());

    std::printf("peer_threads=%d\n", omp_get_max_threads());
    std::printf("peer_real_bytes=%zu\n", sizeof(Real));
    std::printf("peer_particles=%u\n", pd.size());
    std::printf("peer_constraints=%zu\n", model->getConstraints().size());
    std::printf("peer_steps=%d\n", steps);
    std::printf("peer_warmup_steps=%d\n", warmup);
    std::printf("peer_dt_s=%g\n", double(kTimeStep));
    std::printf("peer_ms_per_step=%.6f\n", median(ms));
    std::printf("peer_ms_per_step_best=%.6f\n", *std::min_element(ms.begin(), ms.end()));
    std::printf("peer_ms_per_step_mean=%.6f\n", mean);
    std::printf("peer_total_s=%.6f\n", total);
    std::printf("peer_s_per_sim_s=%.6f\n", total / (double(steps) * double(kTimeStep)));
    std::printf("peer_contacts_max=%zu\n", maxContacts);
    std::printf("peer_cloth_min_y=%.4f\n", double(minY));
    std::printf("peer_cloth_max_y=%.4f\n", double(maxY));
    std::printf("peer_finite=%d\n", finite ? 1 : 0);
    std::fflush(stdout);
    if (!quiet)
        std::fprintf(stderr, "pbd_cloth_collision: %d steps (%g s simulated), %d threads: median %.3f ms/step\n",
                     steps, steps * double(kTimeStep), omp_get_max_threads(), median(ms));

    delete Simulation::getCurrent(); // owns the time step controller; the model is ours
    delete model;
    return finite ? 0 : 1;
}
