// bench_bake: the whole sdfcloth::bakeMesh against a bare OpenVDB meshToLevelSet on the same mesh
// and voxel size, and the winding-number sign against the flood-fill one.
//
// Meshes (../shared/data/meshes): stanford-bunny and ogre (not watertight), spot (closed: Auto
// picks flood fill); resolutions 256 and 512 along the longest axis. The mesh is in memory before
// timing; for the bare call its conversion to OpenVDB vectors is outside the timed region too.
// Variants per (mesh, resolution):
//   bare       openvdb::tools::meshToLevelSet<FloatGrid>(xform, points, tris, 3.0f)
//   flood      bakeMesh, sign = FloodFill (the closed-mesh path; wrong sign on open meshes, but
//              the cost is what is measured)
//   winding    bakeMesh, sign = WindingNumber
//   auto       bakeMesh, sign = Auto (closed meshes only, where it picks flood fill)
// Smoke mode (SDFCLOTH_BENCH_SMOKE=1): a generated icosphere at 32^3, no shared meshes.
#include "common.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>

#include <openvdb/tools/MeshToVolume.h>

#include <cstdio>
#include <map>
#include <memory>
#include <sstream>

namespace {

using namespace sdfcloth;
using namespace sdfcloth::bench;

struct MeshCase {
    TriMesh mesh;
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> tris;
    bool watertight = false;
};

std::map<std::string, std::unique_ptr<MeshCase>> gMeshes;

const MeshCase* getMesh(const std::string& name)
{
    auto it = gMeshes.find(name);
    if (it != gMeshes.end()) return it->second.get();
    auto c = std::make_unique<MeshCase>();
    if (name == "icosphere") {
        c->mesh = makeIcosphere(3);
    } else {
        const std::string path = sharedMesh(name + ".obj");
        if (path.empty()) return gMeshes.emplace(name, nullptr).first->second.get();
        c->mesh = loadMesh(path);
    }
    c->watertight = validateMesh(c->mesh).isWatertight();
    for (const Vec3f& p : c->mesh.positions) c->points.emplace_back(p.x, p.y, p.z);
    for (const Tri& t : c->mesh.triangles) c->tris.emplace_back(t[0], t[1], t[2]);
    return gMeshes.emplace(name, std::move(c)).first->second.get();
}

void BM_Bake(benchmark::State& state, std::string meshName, int resolution, std::string variant)
{
    initializeOpenVdb();
    const MeshCase* m = getMesh(meshName);
    if (!m) {
        state.SkipWithError(("../shared/data/meshes/" + meshName + ".obj not found").c_str());
        for (auto _ : state) {}
        return;
    }
    BakeSettings s;
    s.resolution = resolution;
    const double h = resolveVoxelSize(m->mesh, s);
    if (variant == "bare") {
        const openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(h);
        openvdb::FloatGrid::Ptr grid;
        for (auto _ : state) {
            grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xf, m->points, m->tris, 3.0f);
            benchmark::DoNotOptimize(grid.get());
        }
        state.counters["active_voxels"] = double(grid->activeVoxelCount());
        state.counters["MB"] = double(grid->memUsage()) / 1e6;
        return;
    }
    s.sign = signMethodFromString(variant);
    BakeResult r;
    for (auto _ : state) {
        r = bakeMesh(m->mesh, s);
        benchmark::DoNotOptimize(r.grid.get());
    }
    state.counters["active_voxels"] = double(r.stats.activeVoxels);
    state.counters["MB"] = double(r.stats.memoryBytes) / 1e6;
    state.counters["distance_s"] = r.stats.distanceSeconds;
    state.counters["sign_s"] = r.stats.signSeconds;
    state.SetLabel(std::string("sign used: ") + toString(r.signUsed));
}

std::string benchName(const std::string& mesh, int res, const std::string& variant)
{
    return "Bake/" + mesh + "/r" + std::to_string(res) + "/" + variant;
}

struct Spec {
    std::string mesh;
    std::vector<int> resolutions;
};

std::vector<Spec> specs()
{
    if (smokeMode()) return {{"icosphere", {32}}};
    return {{"stanford-bunny", {256, 512}}, {"ogre", {256, 512}}, {"spot", {256, 512}}};
}

std::vector<std::string> variantsFor(const std::string& mesh)
{
    const MeshCase* m = getMesh(mesh);
    std::vector<std::string> v = {"bare", "flood", "winding"};
    if (m && m->watertight) v.push_back("auto");
    return v;
}

void summarize(const std::map<std::string, SummaryReporter::Result>& results, std::ostream& out)
{
    out << "\n== bench_bake summary: seconds per bake (best of the repetitions) ==\n" << machineLine() << "\n";
    out << "overhead = ours / bare - 1; winding extra = winding - flood\n\n"
        << "| mesh | res | watertight | bare meshToLevelSet s | ours flood s | flood overhead | ours auto s | auto "
           "overhead | ours winding s | winding extra s | winding / flood |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    const auto sec = [&](const std::string& n) -> double {
        const auto it = results.find(n);
        return it == results.end() || it->second.error ? 0.0 : it->second.bestSeconds();
    };
    const auto fmt = [](const char* f, double v, bool ok) {
        char b[48];
        if (ok) std::snprintf(b, sizeof b, f, v);
        else std::snprintf(b, sizeof b, "-");
        return std::string(b);
    };
    for (const Spec& sp : specs()) {
        const MeshCase* m = getMesh(sp.mesh);
        for (int res : sp.resolutions) {
            const double bare = sec(benchName(sp.mesh, res, "bare"));
            const double flood = sec(benchName(sp.mesh, res, "flood"));
            const double wind = sec(benchName(sp.mesh, res, "winding"));
            const double autoS = sec(benchName(sp.mesh, res, "auto"));
            if (bare + flood + wind + autoS == 0.0) continue;
            out << "| " << sp.mesh << " | " << res << " | " << (m && m->watertight ? "yes" : "no") << " | "
                << fmt("%.3f", bare, bare > 0) << " | " << fmt("%.3f", flood, flood > 0) << " | "
                << fmt("%+.1f%%", 100.0 * (flood / bare - 1.0), bare > 0 && flood > 0) << " | "
                << fmt("%.3f", autoS, autoS > 0) << " | "
                << fmt("%+.1f%%", 100.0 * (autoS / bare - 1.0), bare > 0 && autoS > 0) << " | "
                << fmt("%.3f", wind, wind > 0) << " | " << fmt("%+.3f", wind - flood, wind > 0 && flood > 0) << " | "
                << fmt("%.2fx", wind / flood, wind > 0 && flood > 0) << " |\n";
        }
    }
    for (const auto& [name, r] : results) {
        if (r.error) out << "ERROR " << name << ": " << r.errorMessage << "\n";
    }
}

} // namespace

int main(int argc, char** argv)
{
    const auto consoleOptions = SummaryReporter::optionsFromArgs(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    for (const Spec& sp : specs()) {
        for (int res : sp.resolutions) {
            for (const std::string& v : variantsFor(sp.mesh)) {
                auto* b = benchmark::RegisterBenchmark(benchName(sp.mesh, res, v).c_str(), BM_Bake, sp.mesh, res, v)
                              ->UseRealTime()
                              ->Unit(benchmark::kMillisecond);
                // Bakes take seconds: a fixed, small iteration count instead of a time budget.
                if (!smokeMode()) b->Iterations(res >= 512 ? 1 : 2);
            }
        }
    }
    SummaryReporter reporter(summarize, consoleOptions);
    const std::size_t ran = benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    if (ran == 0) std::fprintf(stderr, "no benchmark matched the filter\n");
    return ran == 0 || reporter.anyError() ? 1 : 0;
}
