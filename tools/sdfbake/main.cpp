// sdfbake: bake a mesh into a sparse OpenVDB narrow-band level set, or describe a .vdb file.
//
//   sdfbake mesh.obj                 -> mesh.vdb next to it, and a summary
//   sdfbake mesh.obj -o out.vdb --resolution 512 --band 4 --sign winding
//   sdfbake --info out.vdb
//
// Exit codes: 0 ok, 1 bad input (unreadable/invalid mesh or grid, bad values), 2 bad usage,
// 130 interrupted (Ctrl-C; nothing is written).
#include "cli_checks.h"
#include "cli_common.h"

#include <sdfcloth/bake/accuracy.h>
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/hash.h>
#include <sdfcloth/version.h>

#include <CLI/CLI.hpp>
#include <openvdb/openvdb.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

struct Options {
    std::string input;
    std::string output;
    std::string info;
    double voxelSize = 0.0;
    std::optional<int> resolution; // --resolution; the bake checks its range
    float band = 0.f, exteriorBand = 0.f, interiorBand = 0.f;
    std::string sign = "auto";
    int threads = 0;
    std::uint64_t maxVoxels = BakeSettings{}.maxActiveVoxels;
    bool quiet = false;
    bool noAccuracy = false;
};

std::string defaultOutput(const std::string& input)
{
    fs::path p(input);
    p.replace_extension(".vdb");
    return p.string();
}

int printInfo(const std::string& path)
{
    const openvdb::GridPtrVec grids = readVdb(path);
    std::printf("%s: %zu grid%s\n", path.c_str(), grids.size(), grids.size() == 1 ? "" : "s");
    for (const auto& base : grids) {
        const openvdb::CoordBBox ib = base->evalActiveVoxelBoundingBox();
        const openvdb::BBoxd wb = base->transform().indexToWorld(ib);
        std::printf("\ngrid '%s'\n", base->getName().c_str());
        std::printf("  type          %s, class %s\n", base->valueType().c_str(),
                    openvdb::GridBase::gridClassToString(base->getGridClass()).c_str());
        std::printf("  voxel size    %.6g (world units)\n", base->voxelSize()[0]);
        std::printf("  active voxels %s (%llu), memory %s\n", cli::humanCount(double(base->activeVoxelCount())).c_str(),
                    (unsigned long long)base->activeVoxelCount(), cli::humanBytes(double(base->memUsage())).c_str());
        if (!ib.empty()) {
            const openvdb::Coord d = ib.dim();
            std::printf("  index bbox    [%d %d %d] - [%d %d %d] (%d x %d x %d)\n", ib.min().x(), ib.min().y(),
                        ib.min().z(), ib.max().x(), ib.max().y(), ib.max().z(), d.x(), d.y(), d.z());
            std::printf("  world bbox    (%.6g %.6g %.6g) - (%.6g %.6g %.6g)\n", wb.min().x(), wb.min().y(),
                        wb.min().z(), wb.max().x(), wb.max().y(), wb.max().z());
        }
        if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) {
            float lo = INFINITY, hi = -INFINITY;
            for (auto it = f->cbeginValueOn(); it; ++it) lo = std::fmin(lo, *it), hi = std::fmax(hi, *it);
            std::printf("  background    %.6g\n", f->background());
            if (lo <= hi) std::printf("  active range  [%.6g, %.6g]\n", lo, hi);
            std::printf("  leaf nodes    %llu\n", (unsigned long long)f->tree().leafCount());
        }
        std::printf("  metadata\n");
        for (auto it = base->beginMeta(); it != base->endMeta(); ++it) {
            std::printf("    %-30s %s\n", it->first.c_str(), it->second->str().c_str());
        }
    }
    return cli::kExitOk;
}

int bake(const Options& o)
{
    BakeSettings s;
    s.voxelSize = o.voxelSize;
    if (o.resolution) s.resolution = *o.resolution;
    if (o.band > 0.f) s.exteriorBandVoxels = s.interiorBandVoxels = o.band;
    if (o.exteriorBand > 0.f) s.exteriorBandVoxels = o.exteriorBand;
    if (o.interiorBand > 0.f) s.interiorBandVoxels = o.interiorBand;
    s.sign = signMethodFromString(o.sign);
    s.maxActiveVoxels = o.maxVoxels;

    const std::string output = o.output.empty() ? defaultOutput(o.input) : o.output;
    if (fs::path(output).extension() != ".vdb") {
        throw ValueError(output + ": output file must end in .vdb");
    }
    if (fs::exists(output) && fs::equivalent(output, o.input)) {
        throw ValueError(output + ": output would overwrite the input");
    }

    // Fail on a missing output folder now, not after a long bake.
    const fs::path outDir = fs::path(output).has_parent_path() ? fs::path(output).parent_path() : fs::path(".");
    if (!fs::is_directory(outDir)) throw IoError(output + ": output folder '" + outDir.string() + "' does not exist");

    const auto stopIfInterrupted = [](const char* when) {
        if (cli::interrupted()) throw InterruptedError(std::string("interrupted ") + when);
    };
    cli::ProgressBar bar("sdfbake", !o.quiet);
    s.progress = bar.callback();
    const auto t0 = std::chrono::steady_clock::now();
    const std::string hash = fileContentHash(o.input); // of the bytes that are then loaded
    const TriMesh mesh = loadMesh(o.input);
    const double loadSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stopIfInterrupted("after loading the mesh");
    BakeResult r = bakeMesh(mesh, s, o.input);
    stampSourceFile(*r.grid, o.input, hash);
    BakeAccuracy acc;
    if (!o.noAccuracy) acc = measureBakeAccuracy(mesh, r.grid);
    stopIfInterrupted("before writing");
    writeVdb(output, openvdb::GridCPtrVec{r.grid});
    bar.finish();
    if (o.quiet) return cli::kExitOk;

    const MeshReport& m = r.meshReport;
    std::printf("sdfbake %s: %s -> %s\n", SDFCLOTH_VERSION_STRING, o.input.c_str(), output.c_str());
    std::printf("  mesh      %zu triangles, %zu vertices, %s\n", m.triangles, m.vertices,
                m.isWatertight() ? "watertight" : "NOT watertight");
    if (!m.isWatertight()) {
        std::printf("            %zu boundary, %zu non-manifold, %zu inconsistently oriented edges\n",
                    m.boundaryEdges, m.nonManifoldEdges, m.inconsistentEdges);
    }
    if (m.degenerateTriangles) std::printf("            %zu degenerate triangles\n", m.degenerateTriangles);
    std::printf("  sign      %s (%s)\n", r.signUsed == SignMethod::FloodFill ? "flood fill" : "winding number",
                r.signReason.c_str());
    const openvdb::Coord dim = r.grid->evalActiveVoxelDim();
    std::printf("  grid      voxel %.6g, band %g + %g voxels, %d x %d x %d\n", r.voxelSize,
                double(s.exteriorBandVoxels), double(s.interiorBandVoxels), dim.x(), dim.y(), dim.z());
    std::printf("  voxels    %s active in %s leaves, memory %s\n",
                cli::humanCount(double(r.stats.activeVoxels)).c_str(),
                cli::humanCount(double(r.stats.leafNodes)).c_str(), cli::humanBytes(double(r.stats.memoryBytes)).c_str());
    std::printf("  time      load %.2f s, bake %.2f s (distance %.2f s, sign %.2f s)\n", loadSeconds,
                r.stats.totalSeconds, r.stats.distanceSeconds, r.stats.signSeconds);
    if (!o.noAccuracy) {
        std::printf("  accuracy  surface |phi|: max %.3f, RMS %.3f voxels (%zu samples)\n", acc.surfaceMaxVoxels,
                    acc.surfaceRmsVoxels, acc.surfaceSamples);
        std::printf("            band |phi| - exact: max %.3f, RMS %.3f voxels (%zu samples, %zu sign errors)\n",
                    acc.bandMaxVoxels, acc.bandRmsVoxels, acc.bandSamples, acc.bandSignErrors);
    }
    return cli::kExitOk;
}

} // namespace

int main(int argc, char** argv)
{
    Options o;
    CLI::App app{"sdfbake: bake a triangle mesh into a sparse OpenVDB narrow-band level set (.vdb)"};
    app.set_version_flag("--version", std::string("sdfbake ") + SDFCLOTH_VERSION_STRING);
    app.add_option("mesh", o.input, "Mesh file: OBJ, STL, PLY, OFF, glTF or GLB");
    app.add_option("-o,--output", o.output, "Output .vdb (default: the mesh's path with .vdb)");
    auto* vs = app.add_option("--voxel-size", o.voxelSize, "Voxel edge length in world units")
                   ->check(cli::positiveNumber());
    // The bake's own range (BakeSettings: [4, 65536]), checked as a flag's: usage (2), like --voxel-size.
    auto* res = app.add_option("--resolution", o.resolution, "Voxels along the longest bbox axis, 4 to 65536 (default 256)")
                    ->check(cli::wholeNumberIn(4, 65536));
    vs->excludes(res);
    auto* band = app.add_option("--band", o.band, "Narrow-band half-width in voxels, both sides (default 3)")
                     ->check(cli::positiveNumber());
    app.add_option("--exterior-band", o.exteriorBand, "Exterior half-width in voxels")
        ->excludes(band)
        ->check(cli::positiveNumber());
    app.add_option("--interior-band", o.interiorBand, "Interior half-width in voxels")
        ->excludes(band)
        ->check(cli::positiveNumber());
    app.add_option("--sign", o.sign, "Sign method: auto (flood if watertight, else winding), flood, winding")
        ->check(CLI::IsMember({"auto", "flood", "winding"}));
    app.add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(cli::nonNegativeInteger());
    app.add_option("--max-voxels", o.maxVoxels, "Refuse bakes estimated above this many active voxels");
    app.add_flag("-q,--quiet", o.quiet, "No progress bar, no summary");
    app.add_flag("--no-accuracy", o.noAccuracy, "Skip the accuracy check against exact distances");
    app.add_option("--info", o.info, "Print a .vdb file's grids, stats and metadata, then exit");
    try {
        app.parse(argc, argv);
        if (o.info.empty() && o.input.empty()) throw CLI::RequiredError("mesh (or --info FILE)");
        if (!o.info.empty() && !o.input.empty()) throw CLI::ExcludesError("mesh", "--info");
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? cli::kExitOk : cli::kExitUsage;
    }
    return cli::runTool("sdfbake", o.threads, [&] { return o.info.empty() ? bake(o) : printInfo(o.info); });
}
