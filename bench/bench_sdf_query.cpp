// bench_sdf_query: batched value+gradient queries of a baked level set, VdbSdf::wsSample against
// the samplers OpenVDB and NanoVDB ship, side by side.
//
// Grids: "small" (stanford-bunny at 256^3, ~12 MB) and "large" (stanford-bunny at
// SDFCLOTH_BENCH_LARGE_RES, default 940^3, ~150 MB), baked once and cached in
// <build>/bench-cache. Points: 1M near the surface (within +-2.5 voxels along the normal), in a
// "coherent" order (Morton-sorted, like cloth vertices) and in a "random" order (shuffled).
// Smoke mode (SDFCLOTH_BENCH_SMOKE=1): an analytic sphere level set and 10k points.
//
// Every variant runs over the same tbb::parallel_for(blocked_range(0, n, 1024)) blocks with one
// accessor/sampler per block, under tbb::global_control(max_allowed_parallelism, threads):
//   ours_nano        VdbSdf::wsSample, trilinear, NanoVDB read path (the default)
//   ours_openvdb     VdbSdf::wsSample, trilinear, OpenVDB read path
//   ours_triquad     VdbSdf::wsSample, triquadratic B-spline, NanoVDB read path
//   raw_nanovdb      nanovdb::createSampler<1>(acc): sampler(xyz) + sampler.gradient(xyz),
//                    world->index by grid->worldToIndexF, gradient to world by indexToWorldGradF
//   raw_openvdb      openvdb::tools::BoxSampler::sample(acc, xyz) for the value +
//                    math::BoxStencil (moveTo, gradient) for the world gradient,
//                    world->index by transform().worldToIndex
// The table printed at the end puts them side by side per (grid, order, threads) with
// ours_nano / raw_nanovdb and ours_nano / raw_openvdb (best of the repetitions, see SummaryReporter).
#include "common.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/vdb_sdf.h>

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/OpenToNanoVDB.h>
#include <nanovdb/util/SampleFromVoxels.h>
#include <openvdb/math/Stencils.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

namespace {

using namespace sdfcloth;
using namespace sdfcloth::bench;

constexpr std::size_t kBlock = 1024;



enum class Variant { OursNano, OursOpen, OursTriquad, RawNano, RawOpen };
constexpr Variant kAllVariants[] = {Variant::OursNano, Variant::OursOpen, Variant::OursTriquad,
                                    Variant::RawNano,  Variant::RawOpen};
const char* variantName(Variant v)
{
    switch (v) {
    case Variant::OursNano: return "ours_nano";
    case Variant::OursOpen: return "ours_openvdb";
    case Variant::OursTriquad: return "ours_triquad";
    case Variant::RawNano: return "raw_nanovdb";
    case Variant::RawOpen: return "raw_openvdb";
    }
    return "?";
}

struct GridCase {
    std::string name;        // "small", "large", "sphere"
    std::string description; // what it is, for the summary
    openvdb::FloatGrid::Ptr grid;
    nanovdb::GridHandle<nanovdb::HostBuffer> nanoHandle; // for raw_nanovdb only
    const nanovdb::FloatGrid* nano = nullptr;
    std::unique_ptr<VdbSdf> oursNano, oursOpen, oursTriquad;
    std::vector<Vec3f> coherent, random;
    double voxelSize = 0;
    std::map<Variant, std::string> guardError; // a variant that disagrees with the baselines fails
    std::string guardSummary;
};

// ---- the variants ----------------------------------------------------------------------

void rawNanoVdb(const nanovdb::FloatGrid& g, const Vec3f* pts, std::size_t n, float* phi, Vec3f* grad)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
        auto acc = g.getAccessor();
        auto sampler = nanovdb::createSampler<1>(acc);
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const nanovdb::Vec3f xyz = g.worldToIndexF(nanovdb::Vec3f(pts[i].x, pts[i].y, pts[i].z));
            phi[i] = sampler(xyz);
            const nanovdb::Vec3f gi = sampler.gradient(xyz);
            const nanovdb::Vec3f gw = g.indexToWorldGradF(gi);
            grad[i] = Vec3f(gw[0], gw[1], gw[2]);
        }
    });
}

void rawOpenVdb(const openvdb::FloatGrid& g, const Vec3f* pts, std::size_t n, float* phi, Vec3f* grad)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
        const openvdb::FloatGrid::ConstAccessor acc = g.getConstAccessor();
        openvdb::math::BoxStencil<openvdb::FloatGrid> stencil(g);
        const openvdb::math::Transform& xf = g.transform();
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const openvdb::Vec3d xyz = xf.worldToIndex(openvdb::Vec3d(pts[i].x, pts[i].y, pts[i].z));
            phi[i] = openvdb::tools::BoxSampler::sample(acc, xyz);
            stencil.moveTo(xyz);
            const openvdb::Vec3f gw = stencil.gradient(openvdb::Vec3f(xyz));
            grad[i] = Vec3f(gw[0], gw[1], gw[2]);
        }
    });
}

void runVariant(const GridCase& c, Variant v, const std::vector<Vec3f>& pts, float* phi, Vec3f* grad)
{
    switch (v) {
    case Variant::OursNano: c.oursNano->wsSample(pts.data(), pts.size(), phi, grad); break;
    case Variant::OursOpen: c.oursOpen->wsSample(pts.data(), pts.size(), phi, grad); break;
    case Variant::OursTriquad: c.oursTriquad->wsSample(pts.data(), pts.size(), phi, grad); break;
    case Variant::RawNano: rawNanoVdb(*c.nano, pts.data(), pts.size(), phi, grad); break;
    case Variant::RawOpen: rawOpenVdb(*c.grid, pts.data(), pts.size(), phi, grad); break;
    }
}

// ---- inputs ------------------------------------------------------------------------------

int largeResolution()
{
    const char* v = std::getenv("SDFCLOTH_BENCH_LARGE_RES");
    return v && *v ? std::atoi(v) : 940;
}

std::string fmtMB(std::size_t bytes)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.1f MB", double(bytes) / 1e6);
    return b;
}

/// Compares every variant with the two baselines on the coherent points (the same set as the
/// random ones); fills guardError when values differ by more than 1e-5 world units.
void correctnessGuard(GridCase& c)
{
    const std::size_t n = c.coherent.size();
    std::map<Variant, std::pair<std::vector<float>, std::vector<Vec3f>>> out;
    for (Variant v : kAllVariants) {
        auto& [phi, grad] = out[v];
        phi.resize(n), grad.resize(n);
        runVariant(c, v, c.coherent, phi.data(), grad.data());
    }
    const auto compare = [&](Variant a, Variant b, double valueTol, float gradTol, double fractionTol,
                             double* maxValue, double* gradFraction) {
        double mv = 0.0;
        std::size_t gradOff = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const float va = out[a].first[i], vb = out[b].first[i];
            if (!std::isfinite(va) || !std::isfinite(vb)) { mv = INFINITY; continue; }
            mv = std::fmax(mv, std::fabs(double(va) - double(vb)));
            const Vec3f& ga = out[a].second[i];
            const Vec3f& gb = out[b].second[i];
            // Cell-face ties (float vs double world->index picking the neighbouring cell) flip
            // the piecewise-constant part of the trilinear gradient: count, don't fail on one.
            if (!(length(ga - gb) <= gradTol * std::fmax(1.f, length(gb)))) ++gradOff;
        }
        *maxValue = mv;
        *gradFraction = double(gradOff) / double(std::max<std::size_t>(n, 1));
        return mv <= valueTol && *gradFraction <= fractionTol;
    };
    std::ostringstream summary;
    summary << std::scientific << std::setprecision(2);
    const struct { Variant a, b; double tol; float gradTol; double fractionTol; } checks[] = {
        {Variant::OursNano, Variant::RawNano, 1e-5, 1e-3f, 1e-3},
        {Variant::OursNano, Variant::RawOpen, 1e-5, 1e-3f, 1e-3},
        {Variant::OursOpen, Variant::RawOpen, 1e-5, 1e-3f, 1e-3},
        {Variant::RawNano, Variant::RawOpen, 1e-5, 1e-3f, 1e-3},
        // Triquadratic is a different (smoothing, C1) interpolant: only sanity bounds, one voxel
        // on the value, and the gradient within 50% of the trilinear one but at 1% of points
        // (thin features, where the two differ most).
        {Variant::OursTriquad, Variant::RawOpen, c.voxelSize, 0.5f, 1e-2},
    };
    for (const auto& ck : checks) {
        double mv = 0, gf = 0;
        const bool ok = compare(ck.a, ck.b, ck.tol, ck.gradTol, ck.fractionTol, &mv, &gf);
        summary << "  " << variantName(ck.a) << " vs " << variantName(ck.b) << ": max |dphi| " << mv
                << " (tol " << ck.tol << "), gradients off by > " << ck.gradTol << " relative at " << gf * 100
                << "% of points (tol " << ck.fractionTol * 100 << "%)" << (ok ? "" : "  FAILED") << "\n";
        if (!ok) {
            std::ostringstream e;
            e << variantName(ck.a) << " vs " << variantName(ck.b) << ": max |dphi| " << mv << " (tol " << ck.tol
              << "), gradient mismatches " << gf * 100 << "% (tol " << ck.fractionTol * 100 << "%)";
            // A baseline disagreeing with the other baseline makes every variant suspect.
            if (ck.a == Variant::RawNano) {
                for (Variant v : kAllVariants) c.guardError[v] += e.str() + "; ";
            } else {
                c.guardError[ck.a] += e.str() + "; ";
            }
        }
    }
    c.guardSummary = summary.str();
}

std::unique_ptr<GridCase> prepare(const std::string& name)
{
    initializeOpenVdb();
    auto c = std::make_unique<GridCase>();
    c->name = name;
    TriMesh mesh;
    std::size_t nPoints = 1'000'000;
    if (name == "sphere") {
        const float radius = 1.f, voxel = 0.02f;
        c->grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.f), voxel, 3.f);
        mesh = makeIcosphere(4, radius);
        nPoints = 10'000;
        c->description = "analytic sphere r=1, voxel 0.02 (smoke)";
    } else {
        const std::string path = sharedMesh("stanford-bunny.obj");
        if (path.empty()) return nullptr;
        const int res = name == "small" ? 256 : largeResolution();
        c->grid = cachedBake(path, res, "auto");
        mesh = loadMesh(path);
        c->description = "stanford-bunny at " + std::to_string(res) + "^3";
    }
    c->voxelSize = c->grid->voxelSize()[0];
    c->description += ", " + fmtMB(c->grid->memUsage()) + " (OpenVDB memUsage), " +
                      std::to_string(c->grid->activeVoxelCount()) + " active voxels";
    c->nanoHandle = nanovdb::openToNanoVDB(*c->grid, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Disable);
    c->nano = c->nanoHandle.grid<float>();
    // No far field: the raw samplers have none, and near the band's inner edge (points here reach
    // 2.5 voxels deep) it replaces saturated reads with rebuilt distances, so the guard could not
    // hold ours to the raw values.
    const auto settings = [](SdfInterpolation i, VdbReadPath p) {
        VdbSdfSettings s;
        s.interpolation = i;
        s.readPath = p;
        s.farField = false;
        return s;
    };
    c->oursNano = std::make_unique<VdbSdf>(c->grid, settings(SdfInterpolation::Trilinear, VdbReadPath::NanoVdb));
    c->oursOpen = std::make_unique<VdbSdf>(c->grid, settings(SdfInterpolation::Trilinear, VdbReadPath::OpenVdb));
    c->oursTriquad =
        std::make_unique<VdbSdf>(c->grid, settings(SdfInterpolation::TriquadraticBSpline, VdbReadPath::NanoVdb));
    c->description += ", NanoVDB copy " + fmtMB(c->nanoHandle.size());

    c->coherent = nearSurfacePoints(mesh, nPoints, float(2.5 * c->voxelSize), 12345);
    mortonSort(c->coherent);
    c->random = c->coherent;
    shuffle(c->random, 678);
    correctnessGuard(*c);
    return c;
}

std::mutex gCasesMutex;
std::map<std::string, std::unique_ptr<GridCase>> gCases;

/// The case, prepared on first use (bake or cache read, points, guard); null when unavailable.
const GridCase* getCase(const std::string& name)
{
    std::lock_guard<std::mutex> lock(gCasesMutex);
    auto it = gCases.find(name);
    if (it == gCases.end()) it = gCases.emplace(name, prepare(name)).first;
    return it->second.get();
}

void BM_Query(benchmark::State& state, std::string grid, bool coherent, Variant v, int threads)
{
    const GridCase* c = getCase(grid);
    if (!c) {
        state.SkipWithError("../shared/data/meshes/stanford-bunny.obj not found");
        for (auto _ : state) {}
        return;
    }
    if (const auto it = c->guardError.find(v); it != c->guardError.end()) {
        state.SkipWithError(("correctness guard failed: " + it->second).c_str());
        for (auto _ : state) {}
        return;
    }
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    const std::vector<Vec3f>& pts = coherent ? c->coherent : c->random;
    std::vector<float> phi(pts.size());
    std::vector<Vec3f> grad(pts.size());
    for (auto _ : state) {
        runVariant(*c, v, pts, phi.data(), grad.data());
        benchmark::DoNotOptimize(phi.data());
        benchmark::DoNotOptimize(grad.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pts.size()));
    state.counters["Mpts_s"] =
        benchmark::Counter(double(pts.size()) * 1e-6 * double(state.iterations()), benchmark::Counter::kIsRate);
}

std::string benchName(const std::string& grid, const std::string& order, Variant v, int threads)
{
    return "Query/" + grid + "/" + order + "/" + variantName(v) + "/t" + std::to_string(threads);
}

void summarize(const std::map<std::string, SummaryReporter::Result>& results, std::ostream& out)
{
    out << "\n== bench_sdf_query summary: value+gradient, Mpts/s (best of the repetitions) ==\n";
    out << machineLine() << "\n";
    for (const auto& [name, c] : gCases) {
        if (!c) continue;
        out << "grid " << name << ": " << c->description << "\n";
        out << "correctness guard (" << c->coherent.size() << " points):\n" << c->guardSummary;
    }
    out << "\n| grid | order | threads | ours_nano | ours_openvdb | ours_triquad | raw_nanovdb | raw_openvdb "
           "| ours_nano / raw_nanovdb | ours_nano / raw_openvdb | ours_openvdb / raw_openvdb  |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    const auto mpts = [&](const std::string& n) -> double {
        const auto it = results.find(n);
        return it == results.end() || it->second.error ? 0.0 : it->second.bestItemsPerSecond() * 1e-6;
    };
    const auto cell = [](double v) {
        char b[32];
        if (v > 0) std::snprintf(b, sizeof b, "%.1f", v);
        else std::snprintf(b, sizeof b, "-");
        return std::string(b);
    };
    const auto ratio = [](double a, double b) {
        char buf[32];
        if (a > 0 && b > 0) std::snprintf(buf, sizeof buf, "%.2fx", a / b);
        else std::snprintf(buf, sizeof buf, "-");
        return std::string(buf);
    };
    for (const std::string grid : {"sphere", "small", "large"}) {
        for (const std::string order : {"coherent", "random"}) {
            for (int t : {1, 2}) {
                const double on = mpts(benchName(grid, order, Variant::OursNano, t));
                const double oo = mpts(benchName(grid, order, Variant::OursOpen, t));
                const double oq = mpts(benchName(grid, order, Variant::OursTriquad, t));
                const double rn = mpts(benchName(grid, order, Variant::RawNano, t));
                const double ro = mpts(benchName(grid, order, Variant::RawOpen, t));
                if (on + oo + oq + rn + ro == 0.0) continue;
                out << "| " << grid << " | " << order << " | " << t << " | " << cell(on) << " | " << cell(oo) << " | "
                    << cell(oq) << " | " << cell(rn) << " | " << cell(ro) << " | " << ratio(on, rn) << " | "
                    << ratio(on, ro) << " | " << ratio(oo, ro) << " |\n";
            }
        }
    }
    for (const auto& [name, r] : results) {
        if (r.error) out << "ERROR " << name << ": " << r.errorMessage << "\n";
    }
    out << "targets: ours_nano >= raw_nanovdb (coherent), ours_nano >= 1.5x raw_openvdb\n";
}

} // namespace

int main(int argc, char** argv)
{
    const auto consoleOptions = SummaryReporter::optionsFromArgs(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    const std::vector<std::string> grids =
        smokeMode() ? std::vector<std::string>{"sphere"} : std::vector<std::string>{"small", "large"};
    for (const std::string& grid : grids) {
        for (const std::string order : {"coherent", "random"}) {
            for (Variant v : kAllVariants) {
                for (int t : {1, 2}) {
                    benchmark::RegisterBenchmark(benchName(grid, order, v, t).c_str(), BM_Query, grid,
                                                 order == "coherent", v, t)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
                }
            }
        }
    }
    SummaryReporter reporter(summarize, consoleOptions);
    const std::size_t ran = benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    if (ran == 0) std::fprintf(stderr, "no benchmark matched the filter\n");
    return ran == 0 || reporter.anyError() ? 1 : 0;
}
