// bench_contact: what contact detection and response cost per substep for each contact set, and
// what the closest-point search costs against the error it leaves (the first
// accuracy-vs-time table).
//
// Part 1, contacts on a draped cloth. A 316x316 (100k vertices) makeRectangleModel cloth
// (1 m x 1 m; smoke: 20x20) in a fixed draped state, each vertex at a distance delta from the
// surface, delta/thickness = 0.25 + 0.5 sin(40u) sin(40w) + 0.1 * hash in [-1, 1] (from 0.35
// thickness inside the solid to 0.85 thickness inside the shell). Colliders (<sdf>):
//   sphere      analytic SphereSdf, centre (0, 0.5, 0), r 0.3 m; the cloth within a quarter
//               great circle of the top wraps it, the rest hangs straight down from the equator
//   vdb-sphere  VdbSdf over openvdb::tools::createLevelSetSphere of the same sphere (voxel 2 mm,
//               half width 3 voxels; smoke: 10 mm), the same drape
//   box         analytic BoxSdf, centre (0, 0.5, 0), half extents (0.25, 0.3, 0.6), sharp: the
//               cloth lies on the top and folds down over the two edges along z, which cut
//               between the vertices (where edge and face contacts have something to do)
// Every iteration starts from the same positions, v = (0, -0.5, 0) m/s, xPrev = x - h v,
// h = 2 ms (5 substeps of 10 ms).
//
//   Detect/<sdf>/<set>/<cull>/t<T>   ContactDetector::detect on the fixed state
//   Step/<sdf>/<set>/<cull>/t<T>     the collider effect's part of one substep ("split"
//                                    response): project (detect + positions), v = (x - xPrev)/h,
//                                    solveVelocities; the state is restored between iterations
//                                    (not timed)
// set = vertex | vertex+edge | vertex+edge+face, cull = cull | nocull, T = 1, 2 threads. Baseline:
// vertex (culling is moot there). Counters (once, outside the timed loop): contacts of each kind,
// elements searched/culled, and the error each set leaves after one Step: the deepest point of
// the cloth surface (every triangle's minimum phi, found by a 40-iteration PGD on the analytic
// shape, the exact distance, and its corners) below the thickness shell and below the surface.
//
// Part 2, the closest-point search alone (one thread, a serial loop over the triangles):
//
//   ClosestPoint/<shape>/<opt>/i<k>  closestPointOnTriangle, optimizer pgd | fw, iterations
//                                    k = 1, 5, 10, 20, 40 (tolerance 0: every iteration runs
//                                    unless the search is stationary)
//   ClosestPoint/<shape>/brute/n<N>  min phi over the N-segment barycentric lattice of each
//                                    triangle ((N+1)(N+2)/2 wsValue queries): the baseline
// shape = sphere (analytic, r 0.3) | box-corner (analytic BoxSdf, half extents 0.2, sharp) |
// vdb-sphere (the same sphere, voxel 5 mm, band 0.12 m each side so that it covers the
// triangles; smoke: voxel 10 mm). Triangles: random orientation, edge lengths 0.05-0.1 m (a
// coarse cloth against 0.2-0.3 m features, so phi is far from linear over a triangle); sphere:
// centroid at a distance in [-0.5, 0.5] L of the surface; box-corner: centroid within L of the
// corner. Error, counters computed once outside the timed loop: |phi_found - phi_ref| / L, L the
// triangle's longest edge, max and RMS over the triangles; phi_ref = the smallest of the brute
// lattice (N = 128), PGD with 400 iterations and Frank-Wolfe with 400 iterations.
#include "common.h"

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/sim/collider.h>

#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace sdfcloth;
using namespace sdfcloth::bench;

constexpr float kDt = 0.01f;
constexpr int kSubsteps = 5;
constexpr float kH = kDt / kSubsteps;
constexpr float kThickness = 0.005f;
constexpr float kDensity = 0.2f;
const Vec3f kSphereCenter(0.f, 0.5f, 0.f);
constexpr float kSphereRadius = 0.3f;

int clothSide() { return smokeMode() ? 20 : 316; }
const char* clothName() { return smokeMode() ? "tiny" : "100k"; }

// ---- shared inputs ---------------------------------------------------------------------------

SdfPtr analyticSphere() { return std::make_shared<SphereSdf>(kSphereCenter, kSphereRadius); }

SdfPtr vdbSphere()
{
    static SdfPtr s = [] {
        initializeOpenVdb();
        const float voxel = smokeMode() ? 0.01f : 0.002f;
        openvdb::FloatGrid::Ptr g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
            kSphereRadius, openvdb::Vec3f(kSphereCenter.x, kSphereCenter.y, kSphereCenter.z), voxel, 3.f);
        return SdfPtr(std::make_shared<VdbSdf>(g));
    }();
    return s;
}

/// The grid of part 2: the same sphere with a band wide enough (0.12 m each side) for the
/// closest-point triangles (edges up to 0.1 m), voxel 5 mm (smoke: 10 mm).
SdfPtr wideVdbSphere()
{
    static SdfPtr s = [] {
        initializeOpenVdb();
        const float voxel = smokeMode() ? 0.01f : 0.005f;
        openvdb::FloatGrid::Ptr g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
            kSphereRadius, openvdb::Vec3f(kSphereCenter.x, kSphereCenter.y, kSphereCenter.z), voxel,
            0.12f / voxel);
        return SdfPtr(std::make_shared<VdbSdf>(g));
    }();
    return s;
}

// Part 1's box: a bar the cloth folds over along x (centre (0, 0.5, 0), half extents
// (0.25, 0.3, 0.6): top at y = 0.8, sharp edges along z at x = +-0.25).
const Vec3f kBoxCenter(0.f, 0.5f, 0.f), kBoxHalf(0.25f, 0.3f, 0.6f);

/// Part 1's colliders: the sphere (analytic), the sphere (grid), the box (analytic).
const char* const kSdfs[] = {"sphere", "vdb-sphere", "box"};
SdfPtr sdfByName(const std::string& n)
{
    if (n == "sphere") return analyticSphere();
    if (n == "vdb-sphere") return vdbSphere();
    return std::make_shared<BoxSdf>(kBoxCenter, kBoxHalf, 0.f);
}
/// The exact distance the error is measured with.
SdfPtr exactByName(const std::string& n) { return n == "box" ? sdfByName("box") : analyticSphere(); }

float hash01(std::uint32_t i)
{
    i ^= i >> 16, i *= 0x7feb352dU, i ^= i >> 15, i *= 0x846ca68bU, i ^= i >> 16;
    return float(i) * (1.f / 4294967296.f);
}

struct Drape {
    ClothModel model;
    ClothState state; // x, v, xPrev of the fixed state
};

/// The cloth laid over the sphere ("sphere") or folded over the box's two top edges ("box"),
/// each vertex at distance delta from the surface (see the top of the file).
const Drape& drape(const std::string& shape)
{
    static std::map<std::string, Drape> cache;
    auto it = cache.find(shape);
    if (it != cache.end()) return it->second;
    Drape r;
    RectangleSettings rs;
    rs.columns = rs.rows = clothSide();
    r.model = makeRectangleModel(rs, kDensity);
    r.state = makeRestState(r.model);
    const float arc = 0.5f * float(M_PI) * kSphereRadius;
    const Vec3f v(0.f, -0.5f, 0.f);
    for (std::size_t i = 0; i < r.state.x.size(); ++i) {
        const Vec3f p = r.model.rest.positions[i];
        const float u = p.x, w = p.z;
        const float delta = kThickness * (0.25f + 0.5f * std::sin(40.f * u) * std::sin(40.f * w) +
                                          0.1f * (2.f * hash01(std::uint32_t(i)) - 1.f));
        Vec3f x;
        if (shape == "box") {
            const float top = kBoxCenter.y + kBoxHalf.y, hx = kBoxHalf.x;
            if (std::fabs(u) <= hx) x = Vec3f(u, top + delta, w);
            else x = Vec3f(std::copysign(hx + delta, u), top - (std::fabs(u) - hx), w);
        } else {
            const float rad = std::sqrt(u * u + w * w);
            const float dx = rad > 0.f ? u / rad : 1.f, dz = rad > 0.f ? w / rad : 0.f;
            const float R = kSphereRadius + delta;
            if (rad <= arc) {
                const float th = rad / kSphereRadius;
                x = kSphereCenter + Vec3f(R * std::sin(th) * dx, R * std::cos(th), R * std::sin(th) * dz);
            } else {
                x = kSphereCenter + Vec3f(R * dx, -(rad - arc), R * dz);
            }
        }
        r.state.x[i] = x;
        r.state.v[i] = v;
        r.state.xPrev[i] = x - v * kH;
    }
    return cache.emplace(shape, std::move(r)).first->second;
}
const Drape& drapeFor(const std::string& sdf) { return drape(sdf == "box" ? "box" : "sphere"); }

// ---- part 1: contacts ---------------------------------------------------------------------------

const ContactSet kSets[] = {ContactSet::Vertex, ContactSet::VertexEdge, ContactSet::VertexEdgeFace};

ColliderSettings colliderSettings(ContactSet set, bool culling)
{
    ColliderSettings cs;
    cs.detect.thickness = kThickness;
    cs.detect.set = set;
    cs.detect.culling = culling;
    cs.response = ContactResponse::Split;
    cs.label = "sphere";
    // Every iteration times the same fixed state: warm starts would carry one iteration's
    // converged points into the next and time a search that has nothing left to do. (What
    // they buy in a running simulation: `sdfcloth bench accuracy`, knob "warm start".)
    cs.detect.warmStart = false;
    return cs;
}

/// The detector the collider builds from colliderSettings() (with the split response, its
/// own detection settings).
ContactDetectSettings detectSettings(ContactSet set, bool culling) { return colliderSettings(set, culling).detect; }

std::string setTag(ContactSet s) { return toString(s); }

std::string contactName(const std::string& what, const std::string& sdf, ContactSet set, bool cull, int t)
{
    return what + "/" + sdf + "/" + setTag(set) + "/" + (cull ? "cull" : "nocull") + "/t" + std::to_string(t);
}

struct ContactInfo {
    ContactDetectStats stats;
    float depthShellMax = 0, depthShellRms = 0; // m, below the thickness shell
    float penetrationMax = 0;                   // m, below the surface
};
std::map<std::string, ContactInfo> gContactInfo; // key: sdf/set/cull

void runColliderStep(ColliderEffect& fx, const ClothModel& m, ClothState& s)
{
    SubstepContext ctx;
    ctx.h = kH;
    ctx.time = kH;
    fx.project(m, s, ctx);
    for (std::size_t i = 0; i < s.x.size(); ++i) s.v[i] = (s.x[i] - s.xPrev[i]) * (1.f / kH);
    fx.solveVelocities(m, s, ctx);
}

/// Depth of the cloth surface below the shell after one collider step, measured on the
/// analytic sphere (the exact distance).
ContactInfo measure(const std::string& sdfName, ContactSet set, bool culling)
{
    const Drape& d = drapeFor(sdfName);
    ClothState s = d.state;
    auto fx = makeColliderEffect(d.model, sdfByName(sdfName), colliderSettings(set, culling));
    runColliderStep(*fx, d.model, s);
    ContactInfo info;
    info.stats = fx->stats().detect;
    const SdfPtr exactPtr = exactByName(sdfName);
    const Sdf& exact = *exactPtr;
    ClosestPointSettings cps;
    cps.iterations = 40;
    double sum2 = 0;
    const auto& tris = d.model.rest.triangles;
    for (const Tri& t : tris) {
        const ClosestPoint cp = closestPointOnTriangle(exact, s.x[t[0]], s.x[t[1]], s.x[t[2]], cps);
        float phi = cp.phi;
        for (int q = 0; q < 3; ++q) phi = std::min(phi, exact.wsValue(s.x[t[q]]));
        const float depth = std::max(0.f, kThickness - phi);
        info.depthShellMax = std::max(info.depthShellMax, depth);
        info.penetrationMax = std::max(info.penetrationMax, std::max(0.f, -phi));
        sum2 += double(depth) * depth;
    }
    info.depthShellRms = float(std::sqrt(sum2 / double(tris.size())));
    return info;
}

void setContactCounters(benchmark::State& state, const ContactInfo& info)
{
    state.counters["vc"] = double(info.stats.vertexContacts);
    state.counters["ec"] = double(info.stats.edgeContacts);
    state.counters["fc"] = double(info.stats.faceContacts);
    state.counters["searched"] = double(info.stats.edgesSearched + info.stats.facesSearched);
    state.counters["culled"] = double(info.stats.edgesCulled + info.stats.facesCulled);
    state.counters["depth_max_mm"] = info.depthShellMax * 1e3;
    state.counters["depth_rms_mm"] = info.depthShellRms * 1e3;
    state.counters["pen_max_mm"] = info.penetrationMax * 1e3;
}

const ContactInfo& contactInfo(const std::string& sdf, ContactSet set, bool cull)
{
    const std::string key = sdf + "/" + setTag(set) + "/" + (cull ? "cull" : "nocull");
    auto it = gContactInfo.find(key);
    if (it == gContactInfo.end()) it = gContactInfo.emplace(key, measure(sdf, set, cull)).first;
    return it->second;
}

/// An Sdf that answers every query through another one, but has no reader of its own (the
/// default forwards each query): the detector over it reads a grid one query at a time, as it
/// did before readers. The baseline of the "/per-query" Detect rows.
class PerQuerySdf final : public Sdf {
public:
    explicit PerQuerySdf(SdfPtr inner) : mInner(std::move(inner)) {}
    float wsValue(const Vec3f& p) const override { return mInner->wsValue(p); }
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override { return mInner->wsValueAndGradient(p, grad); }
    void wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const override
    {
        mInner->wsSample(points, n, phi, grad);
    }
    float gradientBound() const override { return mInner->gradientBound(); }
    float wsBoxFloor(const BBox3f& box, float level) const override { return mInner->wsBoxFloor(box, level); }
    float valueCeiling() const override { return mInner->valueCeiling(); }
    BBox3f wsBounds() const override { return mInner->wsBounds(); }
    std::string describe() const override { return mInner->describe() + ", per-query reads"; }

private:
    SdfPtr mInner;
};

void BM_Detect(benchmark::State& state, std::string sdfName, ContactSet set, bool cull, int threads, bool perQuery)
{
    const ContactInfo& info = contactInfo(sdfName, set, cull);
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    const Drape& d = drapeFor(sdfName);
    const SdfPtr sdf = perQuery ? std::make_shared<PerQuerySdf>(sdfByName(sdfName)) : sdfByName(sdfName);
    ContactBuffer buf;
    for (auto _ : state) {
        // A new detector each time: one carried over would hold every element it cleared on
        // this fixed state, and warm-start every search at its answer.
        state.PauseTiming();
        ContactDetector det(d.model, detectSettings(set, cull));
        state.ResumeTiming();
        det.detect(d.model, *sdf, d.state.x.data(), buf);
        benchmark::DoNotOptimize(buf.kind.data());
        benchmark::ClobberMemory();
    }
    if (buf.stats.contacts() != info.stats.contacts())
        state.SkipWithError("detect found a different number of contacts than the collider");
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(d.state.x.size()));
    setContactCounters(state, info);
}

void BM_Step(benchmark::State& state, std::string sdfName, ContactSet set, bool cull, int threads)
{
    const ContactInfo& info = contactInfo(sdfName, set, cull);
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    const Drape& d = drapeFor(sdfName);
    auto fx = makeColliderEffect(d.model, sdfByName(sdfName), colliderSettings(set, cull));
    ClothState s = d.state;
    for (auto _ : state) {
        state.PauseTiming();
        s.x = d.state.x, s.v = d.state.v, s.xPrev = d.state.xPrev;
        state.ResumeTiming();
        runColliderStep(*fx, d.model, s);
        benchmark::ClobberMemory();
    }
    for (const Vec3f& p : s.x)
        if (!isFinite(p)) {
            state.SkipWithError("non-finite positions");
            break;
        }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(d.state.x.size()));
    setContactCounters(state, info);
}

// ---- part 2: the closest-point search -----------------------------------------------------------

constexpr int kIterations[] = {1, 5, 10, 20, 40};
const char* const kShapes[] = {"sphere", "box-corner", "vdb-sphere"};
int bruteN() { return smokeMode() ? 16 : 128; }
std::size_t triangleCount() { return smokeMode() ? 50 : 2000; }

struct TriSet {
    SdfPtr sdf;
    std::vector<std::array<Vec3f, 3>> tris;
    std::vector<float> longest;
    std::vector<float> phiRef; // reference minimum per triangle
    std::vector<float> phiBrute;
};

float bruteMin(const Sdf& sdf, const std::array<Vec3f, 3>& t, int n)
{
    float best = INFINITY;
    const float inv = 1.f / float(n);
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n - i; ++j) {
            const float a = float(i) * inv, b = float(j) * inv, c = 1.f - a - b;
            const Vec3f p = t[0] * c + t[1] * a + t[2] * b;
            best = std::min(best, sdf.wsValue(p));
        }
    return best;
}

Vec3f randomUnit(std::mt19937_64& rng)
{
    std::normal_distribution<float> g(0.f, 1.f);
    for (;;) {
        const Vec3f v(g(rng), g(rng), g(rng));
        if (lengthSq(v) > 1e-6f) return normalizedOrZero(v);
    }
}

const TriSet& triSet(const std::string& shape)
{
    static std::map<std::string, TriSet> cache;
    auto it = cache.find(shape);
    if (it != cache.end()) return it->second;
    TriSet ts;
    const Vec3f boxCenter(0.f, 0.f, 0.f), boxHalf(0.2f, 0.2f, 0.2f);
    if (shape == "sphere") ts.sdf = analyticSphere();
    else if (shape == "vdb-sphere") ts.sdf = wideVdbSphere();
    else ts.sdf = std::make_shared<BoxSdf>(boxCenter, boxHalf, 0.f);
    std::mt19937_64 rng(shape == "box-corner" ? 7 : 11);
    std::uniform_real_distribution<float> uni(0.f, 1.f);
    const std::size_t n = triangleCount();
    while (ts.tris.size() < n) {
        const float L = 0.05f + 0.05f * uni(rng);
        Vec3f centroid;
        if (shape == "box-corner") {
            centroid = boxCenter + boxHalf + randomUnit(rng) * (L * std::cbrt(uni(rng)));
        } else {
            const Vec3f dir = randomUnit(rng);
            centroid = kSphereCenter + dir * (kSphereRadius + L * (uni(rng) - 0.5f));
        }
        // A random triangle: three corners at distance ~ L/sqrt(3) from the centroid in a
        // random plane, the angles jittered.
        const Vec3f nrm = randomUnit(rng);
        Vec3f e1 = normalizedOrZero(cross(nrm, std::fabs(nrm.x) < 0.9f ? Vec3f(1, 0, 0) : Vec3f(0, 1, 0)));
        const Vec3f e2 = cross(nrm, e1);
        std::array<Vec3f, 3> t;
        const float phase = 2.f * float(M_PI) * uni(rng);
        for (int c = 0; c < 3; ++c) {
            const float a = phase + 2.f * float(M_PI) * (float(c) / 3.f + 0.08f * (uni(rng) - 0.5f));
            const float r = L / std::sqrt(3.f) * (0.8f + 0.4f * uni(rng));
            t[c] = centroid + e1 * (r * std::cos(a)) + e2 * (r * std::sin(a));
        }
        const Vec3f mean = (t[0] + t[1] + t[2]) * (1.f / 3.f);
        for (Vec3f& p : t) p += centroid - mean;
        const float lon = std::max({length(t[1] - t[0]), length(t[2] - t[1]), length(t[0] - t[2])});
        ts.tris.push_back(t);
        ts.longest.push_back(lon);
    }
    ClosestPointSettings deep;
    deep.iterations = 400;
    deep.tolerance = 0.f;
    ClosestPointSettings deepFw = deep;
    deepFw.optimizer = ContactOptimizer::FrankWolfe;
    for (const auto& t : ts.tris) {
        const float b = bruteMin(*ts.sdf, t, bruteN());
        const float p = closestPointOnTriangle(*ts.sdf, t[0], t[1], t[2], deep).phi;
        const float f = closestPointOnTriangle(*ts.sdf, t[0], t[1], t[2], deepFw).phi;
        ts.phiBrute.push_back(b);
        ts.phiRef.push_back(std::min({b, p, f}));
    }
    return cache.emplace(shape, std::move(ts)).first->second;
}

struct ErrStats {
    double max = 0, rms = 0, over1e3 = 0; // over1e3: fraction of triangles with error > 1e-3 L
};
ErrStats errors(const TriSet& ts, const std::vector<float>& found)
{
    ErrStats e;
    double s2 = 0;
    for (std::size_t i = 0; i < found.size(); ++i) {
        const double err = std::fabs(double(found[i]) - double(ts.phiRef[i])) / double(ts.longest[i]);
        e.max = std::max(e.max, err);
        s2 += err * err;
        if (err > 1e-3) e.over1e3 += 1;
    }
    e.rms = std::sqrt(s2 / double(found.size()));
    e.over1e3 /= double(found.size());
    return e;
}

std::string cpName(const std::string& shape, const std::string& opt, int k)
{
    return "ClosestPoint/" + shape + "/" + opt + (opt == "brute" ? "/n" : "/i") + std::to_string(k);
}

void setErrCounters(benchmark::State& state, const ErrStats& e, double meanIterations, std::size_t n)
{
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    state.counters["err_max"] = e.max;
    state.counters["err_rms"] = e.rms;
    state.counters["frac_gt_1e-3"] = e.over1e3;
    state.counters["mean_iter"] = meanIterations;
}

/// viaReader: every search through one SdfReader (Sdf::reader(), as the contact detector uses
/// per block of elements) instead of the Sdf overload, which forwards each query on its own.
void BM_ClosestPoint(benchmark::State& state, std::string shape, ContactOptimizer opt, int k, bool viaReader)
{
    const TriSet& ts = triSet(shape);
    const std::unique_ptr<SdfReader> rd = viaReader ? ts.sdf->reader() : nullptr;
    const auto search = [&](const std::array<Vec3f, 3>& t, const ClosestPointSettings& cs) {
        return rd ? closestPointOnTriangle(*rd, t[0], t[1], t[2], cs) : closestPointOnTriangle(*ts.sdf, t[0], t[1], t[2], cs);
    };
    ClosestPointSettings s;
    s.optimizer = opt;
    s.iterations = k;
    s.tolerance = 0.f;
    std::vector<float> found(ts.tris.size());
    double iters = 0;
    for (std::size_t i = 0; i < ts.tris.size(); ++i) {
        const auto& t = ts.tris[i];
        const ClosestPoint cp = search(t, s);
        found[i] = cp.phi;
        iters += cp.iterations;
    }
    for (auto _ : state) {
        float acc = 0.f;
        for (const auto& t : ts.tris) acc += search(t, s).phi;
        benchmark::DoNotOptimize(acc);
    }
    setErrCounters(state, errors(ts, found), iters / double(ts.tris.size()), ts.tris.size());
}

void BM_Brute(benchmark::State& state, std::string shape)
{
    const TriSet& ts = triSet(shape);
    for (auto _ : state) {
        float acc = 0.f;
        for (const auto& t : ts.tris) acc += bruteMin(*ts.sdf, t, bruteN());
        benchmark::DoNotOptimize(acc);
    }
    const int n = bruteN();
    setErrCounters(state, errors(ts, ts.phiBrute), double((n + 1) * (n + 2) / 2), ts.tris.size());
}

// ---- summary ----------------------------------------------------------------------------------

std::string fmt(const char* f, double v)
{
    if (!std::isfinite(v)) return "-";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void summarize(const std::map<std::string, SummaryReporter::Result>& results, std::ostream& out)
{
    const auto get = [&](const std::string& n) -> const SummaryReporter::Result* {
        const auto it = results.find(n);
        return it == results.end() || it->second.error ? nullptr : &it->second;
    };
    const auto counter = [](const SummaryReporter::Result* r, const char* c) {
        if (!r) return double(NAN);
        const auto it = r->counters.find(c);
        return it == r->counters.end() ? NAN : it->second;
    };
    out << "\n== bench_contact summary (best of the repetitions) ==\n" << machineLine() << "\n";
    out << "\nContacts per substep, " << clothName() << " cloth (" << clothSide() << "x" << clothSide()
        << "), fixed draped state, thickness " << kThickness * 1e3
        << " mm, split response, PGD 20 iterations. detect = ContactDetector::detect; step = the collider's "
           "project + v update + solveVelocities. x vertex = time / the vertex-only time (same sdf, threads). "
           "depth = deepest point of the cloth surface below the thickness shell after one step (exact "
           "distance of the analytic shape); pen = below the surface.\n\n"
        << "| sdf | contacts | culling | threads | detect ms | x vertex | step ms | x vertex | vertex/edge/face "
           "contacts | elements searched / culled | depth max mm | depth RMS mm | pen max mm |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string sdf : kSdfs)
        for (int t : {1, 2}) {
            const auto* dv = get(contactName("Detect", sdf, ContactSet::Vertex, true, t));
            const auto* sv = get(contactName("Step", sdf, ContactSet::Vertex, true, t));
            const double dBase = dv ? dv->bestSeconds() : NAN, sBase = sv ? sv->bestSeconds() : NAN;
            for (ContactSet set : kSets)
                for (bool cull : {true, false}) {
                    if (set == ContactSet::Vertex && !cull) continue;
                    const auto* d = get(contactName("Detect", sdf, set, cull, t));
                    const auto* s = get(contactName("Step", sdf, set, cull, t));
                    if (!d && !s) continue;
                    const double ds = d ? d->bestSeconds() : NAN, ss = s ? s->bestSeconds() : NAN;
                    const auto* c = d ? d : s;
                    out << "| " << sdf << " | " << setTag(set) << " | "
                        << (set == ContactSet::Vertex ? "-" : cull ? "on" : "off") << " | " << t << " | "
                        << fmt("%.3f", ds * 1e3) << " | " << fmt("%.2fx", ds / dBase) << " | "
                        << fmt("%.3f", ss * 1e3) << " | " << fmt("%.2fx", ss / sBase) << " | "
                        << fmt("%.0f", counter(c, "vc")) << " / " << fmt("%.0f", counter(c, "ec")) << " / "
                        << fmt("%.0f", counter(c, "fc")) << " | " << fmt("%.0f", counter(c, "searched")) << " / "
                        << fmt("%.0f", counter(c, "culled")) << " | " << fmt("%.3f", counter(c, "depth_max_mm"))
                        << " | " << fmt("%.4f", counter(c, "depth_rms_mm")) << " | "
                        << fmt("%.3f", counter(c, "pen_max_mm")) << " |\n";
                }
        }

    out << "\nThe grid read through one SdfReader per block of elements (Sdf::reader(): its accessor and last "
           "leaf kept from one query to the next) vs one query at a time (PerQuerySdf, the baseline): "
           "ContactDetector::detect, culling on. x per-query = reader time / per-query time.\n\n"
        << "| sdf | contacts | threads | detect ms, reader | detect ms, per-query | x per-query |\n"
        << "|---|---|---|---|---|---|\n";
    for (ContactSet set : {ContactSet::VertexEdge, ContactSet::VertexEdgeFace})
        for (int t : {1, 2}) {
            const auto* r = get(contactName("Detect", "vdb-sphere", set, true, t));
            const auto* q = get(contactName("Detect", "vdb-sphere", set, true, t) + "/per-query");
            if (!r || !q) continue;
            out << "| vdb-sphere | " << setTag(set) << " | " << t << " | " << fmt("%.3f", r->bestSeconds() * 1e3)
                << " | " << fmt("%.3f", q->bestSeconds() * 1e3) << " | "
                << fmt("%.2fx", r->bestSeconds() / q->bestSeconds()) << " |\n";
        }

    out << "\nClosest point on a triangle (closestPointOnTriangle, one thread, " << triangleCount()
        << " triangles per shape, tolerance 0). err = |phi_found - phi_ref| / longest edge; phi_ref = min of the "
           "brute lattice, PGD 400 and FW 400. x brute = brute time / time (speed-up); x pgd20 = time / PGD-20 "
           "time.\n\n"
        << "| shape | search | iterations | ns/triangle | x brute | x pgd20 | err max | err RMS | share err > 1e-3 "
           "| mean iterations run |\n"
        << "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string shape : kShapes) {
        const auto* brute = get(cpName(shape, "brute", bruteN()));
        const auto* pgd20 = get(cpName(shape, "pgd", 20));
        const double n = double(triangleCount());
        const double bs = brute ? brute->bestSeconds() : NAN, ps = pgd20 ? pgd20->bestSeconds() : NAN;
        const auto row = [&](const SummaryReporter::Result* r, const std::string& label, const std::string& it) {
            if (!r) return;
            const double sec = r->bestSeconds();
            out << "| " << shape << " | " << label << " | " << it << " | " << fmt("%.0f", sec / n * 1e9) << " | "
                << fmt("%.1fx", bs / sec) << " | " << fmt("%.2fx", sec / ps) << " | "
                << fmt("%.2e", counter(r, "err_max")) << " | " << fmt("%.2e", counter(r, "err_rms")) << " | "
                << fmt("%.1f%%", 100.0 * counter(r, "frac_gt_1e-3")) << " | " << fmt("%.1f", counter(r, "mean_iter"))
                << " |\n";
        };
        row(brute, "brute lattice", "n" + std::to_string(bruteN()) + " (" +
                                        std::to_string((bruteN() + 1) * (bruteN() + 2) / 2) + " queries)");
        for (const std::string opt : {"pgd", "fw", "pgd-reader", "fw-reader"})
            for (int k : kIterations)
                row(get(cpName(shape, opt, k)),
                    std::string(opt.rfind("pgd", 0) == 0 ? "PGD" : "Frank-Wolfe") +
                        (opt.find("-reader") != std::string::npos ? ", one reader" : ""),
                    std::to_string(k));
    }
    for (const auto& [name, r] : results)
        if (r.error) out << "ERROR " << name << ": " << r.errorMessage << "\n";
}

} // namespace

int main(int argc, char** argv)
{
    const auto consoleOptions = SummaryReporter::optionsFromArgs(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    for (const std::string sdf : kSdfs)
        for (ContactSet set : kSets)
            for (bool cull : {true, false}) {
                if (set == ContactSet::Vertex && !cull) continue; // nothing to cull
                for (int t : {1, 2}) {
                    benchmark::RegisterBenchmark(contactName("Detect", sdf, set, cull, t).c_str(), BM_Detect, sdf, set,
                                                 cull, t, false)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
                    if (sdf == "vdb-sphere" && set != ContactSet::Vertex && cull)
                        benchmark::RegisterBenchmark((contactName("Detect", sdf, set, cull, t) + "/per-query").c_str(),
                                                     BM_Detect, sdf, set, cull, t, true)
                            ->UseRealTime()
                            ->Unit(benchmark::kMillisecond);
                    benchmark::RegisterBenchmark(contactName("Step", sdf, set, cull, t).c_str(), BM_Step, sdf, set,
                                                 cull, t)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
                }
            }
    for (const std::string shape : kShapes) {
        benchmark::RegisterBenchmark(cpName(shape, "brute", bruteN()).c_str(), BM_Brute, shape)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
        for (int k : kIterations) {
            // The grid also through a reader: the Sdf overload (per-query reads) is its baseline.
            for (bool viaReader : {false, true}) {
                if (viaReader && shape != "vdb-sphere") continue;
                const std::string suffix = viaReader ? "-reader" : "";
                benchmark::RegisterBenchmark(cpName(shape, "pgd" + suffix, k).c_str(), BM_ClosestPoint, shape,
                                             ContactOptimizer::ProjectedGradient, k, viaReader)
                    ->UseRealTime()
                    ->Unit(benchmark::kMicrosecond);
                benchmark::RegisterBenchmark(cpName(shape, "fw" + suffix, k).c_str(), BM_ClosestPoint, shape,
                                             ContactOptimizer::FrankWolfe, k, viaReader)
                    ->UseRealTime()
                    ->Unit(benchmark::kMicrosecond);
            }
        }
    }
    SummaryReporter reporter(summarize, consoleOptions);
    const std::size_t ran = benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    if (ran == 0) std::fprintf(stderr, "no benchmark matched the filter\n");
    return ran == 0 || reporter.anyError() ? 1 : 0;
}
