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
//   cand_nano        a copy of ours_nano's kernel with the changes proposed for vdb_sdf.cpp
//                    (see the candidate namespace below and bench/README.md)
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


// ---- candidate kernel --------------------------------------------------------------------
// A copy of VdbSdf's trilinear NanoVDB kernel (libsdfcloth/src/sdf/vdb_sdf.cpp) with the two
// changes proposed for it, so they can be measured side by side ("cand_nano"):
//  1. the per-point loop is specialised (template) on what the library decides at run time per
//     point (interpolation, phi/grad requested, axis-aligned transform) and keeps the transform
//     in locals, outputs __restrict: no per-point branches on settings, no reloads of the
//     transform after each float store (which may alias it), kernel fully inlined;
//  2. cells straddling a leaf boundary (i, j or k = 7 mod 8: a third of random points) resolve
//     each distinct neighbouring leaf once (2, 4 or 8 probeLeaf) and read from the leaf arrays,
//     instead of 8 accessor getValue() calls.
namespace candidate {

constexpr int kLeafMask = ~7;
inline int leafOffset(int i, int j, int k) { return ((i & 7) << 6) | ((j & 7) << 3) | (k & 7); }

struct NanoSource {
    explicit NanoSource(const nanovdb::FloatGrid& g) : acc(g.getAccessor()) {}
    const float* leafValues(int i, int j, int k, float* tileValue)
    {
        const int oi = i & kLeafMask, oj = j & kLeafMask, ok = k & kLeafMask;
        if (oi != ci || oj != cj || ok != ck || !cacheValid) {
            const nanovdb::Coord ijk(i, j, k);
            const auto* leaf = acc.probeLeaf(ijk);
            cachedLeaf = leaf ? leaf->data()->mValues : nullptr;
            cachedTile = leaf ? 0.f : acc.getValue(ijk);
            ci = oi, cj = oj, ck = ok;
            cacheValid = true;
        }
        *tileValue = cachedTile;
        return cachedLeaf;
    }
    nanovdb::FloatGrid::AccessorType acc;
    const float* cachedLeaf = nullptr;
    float cachedTile = 0.f;
    int ci = 0, cj = 0, ck = 0;
    bool cacheValid = false;
};

__attribute__((always_inline)) inline float trilinear(NanoSource& src, float x, float y, float z, float g[3])
{
    const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const int i = int(fx), j = int(fy), k = int(fz);
    const float tx = x - fx, ty = y - fy, tz = z - fz;
    float v[8]; // v[(di<<2)|(dj<<1)|dk]
    const int ei = (i & 7) == 7, ej = (j & 7) == 7, ek = (k & 7) == 7;
    if (!(ei | ej | ek)) {
        float tile;
        if (const float* d = src.leafValues(i, j, k, &tile)) {
            const int b = leafOffset(i, j, k);
            v[0] = d[b], v[1] = d[b + 1], v[2] = d[b + 8], v[3] = d[b + 9];
            v[4] = d[b + 64], v[5] = d[b + 65], v[6] = d[b + 72], v[7] = d[b + 73];
        } else {
            g[0] = g[1] = g[2] = 0.f;
            return tile;
        }
    } else {
        // Leaf m holds corner (di,dj,dk) iff m = (di&ei, dj&ej, dk&ek): look each up once.
        const float* leafData[8];
        float tileValue[8];
        for (int m = 0; m < 8; ++m) {
            const int di = m >> 2, dj = (m >> 1) & 1, dk = m & 1;
            if ((di > ei) | (dj > ej) | (dk > ek)) continue;
            const nanovdb::Coord c(i + di, j + dj, k + dk);
            const auto* leaf = src.acc.probeLeaf(c);
            leafData[m] = leaf ? leaf->data()->mValues : nullptr;
            tileValue[m] = leaf ? 0.f : src.acc.getValue(c);
        }
        for (int m = 0; m < 8; ++m) {
            const int di = m >> 2, dj = (m >> 1) & 1, dk = m & 1;
            const int lm = ((di & ei) << 2) | ((dj & ej) << 1) | (dk & ek);
            v[m] = leafData[lm] ? leafData[lm][leafOffset(i + di, j + dj, k + dk)] : tileValue[lm];
        }
    }
    const float a00 = v[0] + tz * (v[1] - v[0]), a01 = v[2] + tz * (v[3] - v[2]);
    const float a10 = v[4] + tz * (v[5] - v[4]), a11 = v[6] + tz * (v[7] - v[6]);
    const float b0 = a00 + ty * (a01 - a00), b1 = a10 + ty * (a11 - a10);
    const float dz00 = v[1] - v[0], dz01 = v[3] - v[2], dz10 = v[5] - v[4], dz11 = v[7] - v[6];
    const float dz0 = dz00 + ty * (dz01 - dz00), dz1 = dz10 + ty * (dz11 - dz10);
    g[2] = dz0 + tx * (dz1 - dz0);
    const float dy0 = a01 - a00, dy1 = a11 - a10;
    g[1] = dy0 + tx * (dy1 - dy0);
    g[0] = b1 - b0;
    return b0 + tx * (b1 - b0);
}

/// World -> index as VdbSdf extracts it: idx = M (p - t).
struct Map {
    float m[9], t[3];
    bool axisAligned;
    explicit Map(const openvdb::math::Transform& xf)
    {
        const openvdb::Vec3d o = xf.indexToWorld(openvdb::Vec3d(0, 0, 0));
        openvdb::Mat3d a;
        for (int c = 0; c < 3; ++c) {
            openvdb::Vec3d e(0, 0, 0);
            e[c] = 1.0;
            const openvdb::Vec3d w = xf.indexToWorld(e) - o;
            for (int r = 0; r < 3; ++r) a(r, c) = w[r];
        }
        const openvdb::Mat3d inv = a.inverse();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[3 * r + c] = float(inv(r, c));
        for (int n = 0; n < 3; ++n) t[n] = float(o[n]);
        axisAligned = m[1] == 0 && m[2] == 0 && m[3] == 0 && m[5] == 0 && m[6] == 0 && m[7] == 0;
    }
};

template <bool AxisAligned>
void sampleRange(const nanovdb::FloatGrid& g, const Map& map, const Vec3f* __restrict pts, std::size_t b,
                 std::size_t e, float* __restrict phi, Vec3f* __restrict grad)
{
    NanoSource src(g);
    float m[9], t[3];
    for (int n = 0; n < 9; ++n) m[n] = map.m[n];
    for (int n = 0; n < 3; ++n) t[n] = map.t[n];
    constexpr float kFar = float(1 << 30);
    for (std::size_t i = b; i != e; ++i) {
        const float px = pts[i].x - t[0], py = pts[i].y - t[1], pz = pts[i].z - t[2];
        float x, y, z;
        if (AxisAligned) {
            x = m[0] * px, y = m[4] * py, z = m[8] * pz;
        } else {
            x = m[0] * px + m[1] * py + m[2] * pz;
            y = m[3] * px + m[4] * py + m[5] * pz;
            z = m[6] * px + m[7] * py + m[8] * pz;
        }
        x = std::fmin(std::fmax(x, -kFar), kFar);
        y = std::fmin(std::fmax(y, -kFar), kFar);
        z = std::fmin(std::fmax(z, -kFar), kFar);
        float gi[3];
        phi[i] = trilinear(src, x, y, z, gi);
        if (AxisAligned) grad[i] = Vec3f(m[0] * gi[0], m[4] * gi[1], m[8] * gi[2]);
        else grad[i] = Vec3f(m[0] * gi[0] + m[3] * gi[1] + m[6] * gi[2], m[1] * gi[0] + m[4] * gi[1] + m[7] * gi[2],
                             m[2] * gi[0] + m[5] * gi[1] + m[8] * gi[2]);
    }
}

void sample(const nanovdb::FloatGrid& g, const Map& map, const Vec3f* pts, std::size_t n, float* phi, Vec3f* grad)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock), [&](const tbb::blocked_range<std::size_t>& r) {
        if (map.axisAligned) sampleRange<true>(g, map, pts, r.begin(), r.end(), phi, grad);
        else sampleRange<false>(g, map, pts, r.begin(), r.end(), phi, grad);
    });
}

} // namespace candidate

enum class Variant { OursNano, OursOpen, OursTriquad, RawNano, RawOpen, CandNano };
constexpr Variant kAllVariants[] = {Variant::OursNano, Variant::OursOpen, Variant::OursTriquad,
                                    Variant::RawNano,  Variant::RawOpen,  Variant::CandNano};
const char* variantName(Variant v)
{
    switch (v) {
    case Variant::OursNano: return "ours_nano";
    case Variant::OursOpen: return "ours_openvdb";
    case Variant::OursTriquad: return "ours_triquad";
    case Variant::RawNano: return "raw_nanovdb";
    case Variant::RawOpen: return "raw_openvdb";
    case Variant::CandNano: return "cand_nano";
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
    std::unique_ptr<candidate::Map> candMap;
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
    case Variant::CandNano: candidate::sample(*c.nano, *c.candMap, pts.data(), pts.size(), phi, grad); break;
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
        {Variant::CandNano, Variant::RawNano, 1e-5, 1e-3f, 1e-3},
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
    c->oursNano = std::make_unique<VdbSdf>(c->grid, VdbSdfSettings{SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
    c->oursOpen = std::make_unique<VdbSdf>(c->grid, VdbSdfSettings{SdfInterpolation::Trilinear, VdbReadPath::OpenVdb});
    c->oursTriquad =
        std::make_unique<VdbSdf>(c->grid, VdbSdfSettings{SdfInterpolation::TriquadraticBSpline, VdbReadPath::NanoVdb});
    c->candMap = std::make_unique<candidate::Map>(c->grid->transform());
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
           "| ours_nano / raw_nanovdb | ours_nano / raw_openvdb | ours_openvdb / raw_openvdb | cand_nano | cand_nano / ours_nano |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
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
                const double cn = mpts(benchName(grid, order, Variant::CandNano, t));
                if (on + oo + oq + rn + ro + cn == 0.0) continue;
                out << "| " << grid << " | " << order << " | " << t << " | " << cell(on) << " | " << cell(oo) << " | "
                    << cell(oq) << " | " << cell(rn) << " | " << cell(ro) << " | " << ratio(on, rn) << " | "
                    << ratio(on, ro) << " | " << ratio(oo, ro) << " | " << cell(cn) << " | " << ratio(cn, on) << " |\n";
            }
        }
    }
    for (const auto& [name, r] : results) {
        if (r.error) out << "ERROR " << name << ": " << r.errorMessage << "\n";
    }
    out << "targets: ours_nano >= raw_nanovdb (coherent), ours_nano >= 1.5x raw_openvdb\n"
           "cand_nano: a copy of ours_nano's kernel with the changes proposed in bench/README.md\n";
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
