#include "bench_accuracy.h"

#include "cli_common.h"
#include "report_util.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/mesh_sdf.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/penetration.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

namespace fs = std::filesystem;

namespace sdfcloth::cli {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

/// Every knob the sweep turns. grid 0: the analytic collider itself.
struct Config {
    int grid = 0;
    SdfInterpolation sampler = SdfInterpolation::Trilinear;
    ContactSet contacts = ContactSet::VertexEdgeFace;
    ContactOptimizer optimizer = ContactOptimizer::ProjectedGradient;
    int iterations = 20;
    bool culling = true;
    bool warmStart = true;
    int substeps = 5;
    ContactResponse response = ContactResponse::Split;
    VdbReadPath readPath = VdbReadPath::NanoVdb;
    /// Narrow band of the sampled grid, voxels each side; 0: auto (the contact shell plus 3
    /// voxels outside, 3 inside).
    float band = 0.f;
    /// Per collider, where they differ (a preset's qualityContacts); empty: `contacts` on all.
    std::vector<ContactSet> colliderContacts;

    std::string key() const
    {
        // Vertex contacts never run the closest-point search nor cull elements: optimizer,
        // iterations, culling and warm starts change nothing there, so such runs are the same run (measured
        // once; two timings of identical work would differ only by the machine's noise).
        bool searched = contacts != ContactSet::Vertex;
        for (ContactSet c : colliderContacts) searched = searched || c != ContactSet::Vertex;
        std::ostringstream s;
        s << grid << '/' << int(sampler) << '/' << int(contacts) << '/';
        if (searched) s << int(optimizer) << '/' << iterations << '/' << culling << '/' << warmStart << '/';
        s << substeps << '/' << int(response) << '/' << int(readPath) << '/' << band;
        for (ContactSet c : colliderContacts) s << '/' << int(c);
        return s.str();
    }
};

const char* samplerName(SdfInterpolation s) { return s == SdfInterpolation::Trilinear ? "trilinear" : "triquadratic"; }
const char* readPathName(VdbReadPath r) { return r == VdbReadPath::NanoVdb ? "nanovdb" : "openvdb"; }
std::string bandName(float b)
{
    if (b <= 0.f) return "auto";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(b));
    return buf;
}

/// What one configuration measured.
struct Metrics {
    double msPerFrame = 0.0;
    /// Stages of that frame time, ms per frame, from the repeat whose frame time is the median:
    /// collider detection (frame mapping, continuous sweep, ContactDetector) and response
    /// (ColliderStats timers, all colliders), and the rest of the step (forces, constraints,
    /// velocity update, damping). detect + respond + solve = msPerFrame.
    double detectMs = 0.0, respondMs = 0.0, solveMs = 0.0;
    double bakeMs = 0.0;       ///< grid sampling, ms (0: analytic)
    double voxelM = 0.0;
    double bandOutM = 0.0, bandInM = 0.0; ///< the grid's narrow band, m (0: analytic)
    double sdfRmsM = 0.0, sdfMaxM = 0.0; ///< grid vs exact; 0 for analytic
    double penMaxM = 0.0, penMeanM = 0.0, penVertexMaxM = 0.0;
    double solutionRmsM = 0.0;
    /// Contact point vs brute force: on triangles within the contact shell, how much higher the
    /// lowest phi the configuration's contact set and search find is than the lowest phi of a
    /// dense barycentric sampling (same Sdf), m: RMS and max over triangles and measured frames.
    double contactRmsM = 0.0, contactMaxM = 0.0;
    double jitterRmsM = -1.0; ///< < 0: the scene has no metrics.jitter
    bool finite = true;
    bool valid = true; ///< finite and penMax <= thickness
    bool onFront = false;
    std::vector<Vec3f> finalX;
};

struct Row {
    std::string knob, value;
    Config config;
    std::string key; ///< into the scene's metrics map
};

/// A sampled grid of the first collider ("sdf.sample": built with the simulation, no file).
struct Grid {
    double voxel = 0.0;
    double exteriorM = 0.0, interiorM = 0.0;
};

/// One scene's sweep.
class SceneBench {
public:
    SceneBench(const AccuracyOptions& o, const std::string& path) : mOpt(o), mPath(path)
    {
        mScene = loadScene(path);
        if (o.frames > 0) mScene.frames = o.frames;
        else if (o.quick) mScene.frames = std::min(mScene.frames, 120);
        if (mScene.effects.colliders.empty()) throw ValueError(path + ": effects.colliders: the sweep needs a collider");
        mName = fs::path(path).stem().string();
        for (std::size_t i = 0; i < mScene.effects.colliders.size(); ++i) {
            const ColliderDesc& c = mScene.effects.colliders[i];
            if (std::holds_alternative<VdbColliderDesc>(c.shape) || !c.motion.empty()) mExact.push_back(nullptr);
            else mExact.push_back(buildColliderSdf(mScene, i));
        }
        if (!mExact[0]) {
            throw ValueError(path + ": effects.colliders[0]: the sweep needs an analytic, static first collider "
                                    "(its exact distance is the reference)");
        }
        mThickness = mScene.effects.colliders[0].settings.detect.thickness;
        const ColliderDesc& c0 = mScene.effects.colliders[0];
        mBase.contacts = c0.settings.detect.set;
        mBase.optimizer = c0.settings.detect.search.optimizer;
        mBase.iterations = c0.settings.detect.search.iterations;
        mBase.culling = c0.settings.detect.culling;
        mBase.warmStart = c0.settings.detect.warmStart;
        mBase.substeps = mScene.substeps;
        mBase.response = c0.settings.response;
        mRegion = gridRegion();
    }

    const std::string& name() const { return mName; }
    const SceneDesc& scene() const { return mScene; }
    double thickness() const { return mThickness; }
    const Config& base() const { return mBase; }
    const std::vector<Row>& rows() const { return mRows; }
    const Metrics& metrics(const std::string& key) const { return mMetrics.at(key); }
    const Config& reference() const { return mRef; }

    void run()
    {
        const bool q = mOpt.quick;
        // The reference first: every other run's solution error is against it.
        mRef = mBase;
        mRef.grid = 0;
        mRef.substeps = 20;
        mRef.contacts = ContactSet::VertexEdgeFace;
        mRef.iterations = 40;
        add("reference", "finest", mRef);
        add("baseline", "scene", mBase);

        const std::vector<int> grids = q ? std::vector<int>{32, 128} : std::vector<int>{32, 64, 128, 256, 512};
        add("collider", "analytic", mBase);
        for (int n : grids) {
            Config c = mBase;
            c.grid = n;
            add("collider", "grid " + std::to_string(n), c);
        }
        const int samplerGrid = q ? 32 : 128;
        for (SdfInterpolation s : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
            Config c = mBase;
            c.grid = samplerGrid;
            c.sampler = s;
            add("sampler", std::string(samplerName(s)) + " (grid " + std::to_string(samplerGrid) + ")", c);
        }
        // Read path: the same grid through NanoVDB or the OpenVDB tree (same values, other time).
        for (VdbReadPath rp : {VdbReadPath::NanoVdb, VdbReadPath::OpenVdb}) {
            Config c = mBase;
            c.grid = samplerGrid;
            c.readPath = rp;
            add("read path", std::string(readPathName(rp)) + " (grid " + std::to_string(samplerGrid) + ")", c);
        }
        // Band width, voxels each side, on a grid fine enough that the thinnest bands are
        // thinner than the contact shell (the field saturates before the cloth reaches it).
        const int bandGrid = q ? 128 : 256;
        for (float bw : q ? std::vector<float>{0.f, 0.5f, 6.f} : std::vector<float>{0.f, 0.5f, 1.f, 1.5f, 3.f, 6.f}) {
            Config c = mBase;
            c.grid = bandGrid;
            c.band = bw;
            add("band", bandName(bw) + " (grid " + std::to_string(bandGrid) + ")", c);
        }
        for (ContactSet s : {ContactSet::Vertex, ContactSet::VertexEdge, ContactSet::VertexEdgeFace}) {
            Config c = mBase;
            c.contacts = s;
            add("contacts", toString(s), c);
        }
        for (ContactOptimizer s : {ContactOptimizer::ProjectedGradient, ContactOptimizer::FrankWolfe}) {
            Config c = mBase;
            c.optimizer = s;
            add("optimizer", toString(s), c);
        }
        for (int n : q ? std::vector<int>{1, 5, 40} : std::vector<int>{1, 2, 5, 10, 20, 40}) {
            Config c = mBase;
            c.iterations = n;
            add("iterations", std::to_string(n), c);
        }
        for (bool on : {true, false}) {
            Config c = mBase;
            c.culling = on;
            add("culling", on ? "on" : "off", c);
        }
        // Warm starts, alone and where they matter most: at few iterations.
        for (int n : q ? std::vector<int>{0} : std::vector<int>{0, 1, 2}) {
            for (bool on : {true, false}) {
                Config c = mBase;
                c.warmStart = on;
                if (n) c.iterations = n;
                add("warm start", std::string(on ? "on" : "off") + (n ? ", iterations " + std::to_string(n) : ""), c);
            }
        }
        for (int n : q ? std::vector<int>{1, 5, 20} : std::vector<int>{1, 2, 5, 10, 20}) {
            Config c = mBase;
            c.substeps = n;
            add("substeps", std::to_string(n), c);
        }
        for (ContactResponse r : {ContactResponse::Pbd, ContactResponse::Velocity, ContactResponse::Split}) {
            Config c = mBase;
            c.response = r;
            add("response", toString(r), c);
        }
        // Combinations: the front is made of knobs turned together.
        for (int s : q ? std::vector<int>{2, 10} : std::vector<int>{2, 5, 10, 20})
            for (int it : q ? std::vector<int>{5, 20} : std::vector<int>{5, 10, 40}) {
                Config c = mBase;
                c.substeps = s;
                c.iterations = it;
                add("combo", "substeps " + std::to_string(s) + ", iterations " + std::to_string(it), c);
            }
        // Vertex contacts at other substep counts (where the presets give smooth solids them).
        for (int s : q ? std::vector<int>{} : std::vector<int>{2, 10, 20}) {
            Config c = mBase;
            c.contacts = ContactSet::Vertex;
            c.substeps = s;
            add("combo", "vertex contacts, substeps " + std::to_string(s), c);
        }
        for (int g : q ? std::vector<int>{} : std::vector<int>{64, 128})
            for (int s : {2, 10}) {
                Config c = mBase;
                c.grid = g;
                c.substeps = s;
                add("combo", "grid " + std::to_string(g) + ", substeps " + std::to_string(s), c);
            }
        for (QualityPreset p : {QualityPreset::Draft, QualityPreset::Production, QualityPreset::Hero})
            add("preset", toString(p), presetConfig(p));

        // Every distinct configuration once, the reference first.
        const std::size_t total = mOrder.size();
        for (std::size_t i = 0; i < total; ++i) {
            const std::string& key = mOrder[i];
            if (!mOpt.quiet) {
                std::fprintf(stderr, "sdfcloth bench accuracy: %s: run %zu/%zu (%s)\n", mName.c_str(), i + 1, total,
                             mFirstLabel[key].c_str());
            }
            mMetrics[key] = measure(mConfigs[key]);
        }
        markFront();
    }

    /// The preset's settings on this scene, as `simulate --quality` applies them.
    Config presetConfig(QualityPreset p) const
    {
        const QualitySettings qs = qualitySettings(p);
        SceneDesc applied = mScene;
        applyQualityPreset(applied, p, true);
        Config c = mBase;
        c.substeps = qs.substeps;
        c.contacts = applied.effects.colliders[0].settings.detect.set;
        c.optimizer = qs.optimizer;
        c.iterations = qs.iterations;
        c.culling = qs.culling;
        c.response = qs.response;
        for (const ColliderDesc& d : applied.effects.colliders) c.colliderContacts.push_back(d.settings.detect.set);
        bool same = true;
        for (ContactSet s : c.colliderContacts) same = same && s == c.contacts;
        if (same) c.colliderContacts.clear(); // one set on all: the sweep's own configuration
        return c;
    }

    /// The fastest valid configuration with solution error <= err, and its time.
    double frontTimeAt(double err) const
    {
        double best = INFINITY;
        for (const auto& [key, m] : mMetrics)
            if (m.valid && m.solutionRmsM <= err) best = std::min(best, m.msPerFrame);
        return best;
    }

private:
    void add(const std::string& knob, const std::string& value, const Config& c)
    {
        const std::string key = c.key();
        if (!mConfigs.count(key)) {
            mConfigs[key] = c;
            mOrder.push_back(key);
            mFirstLabel[key] = knob + " " + value;
        }
        mRows.push_back({knob, value, c, key});
    }

    /// Where grids are sampled: the first collider's bounds, or for an unbounded solid (a
    /// plane) the cloth's rest box grown by its own size on every side (its reach).
    BBox3f gridRegion() const
    {
        BBox3f b = mExact[0]->wsBounds();
        bool finite = !b.empty();
        for (int a = 0; a < 3; ++a) finite = finite && std::isfinite(b.min[a]) && std::isfinite(b.max[a]);
        if (finite) return b;
        const Simulation sim = buildSimulation(mScene);
        BBox3f c;
        for (const Vec3f& p : sim.state.x) c.expand(p);
        float ext = 0.f;
        for (int a = 0; a < 3; ++a) ext = std::max(ext, c.max[a] - c.min[a]);
        BBox3f r;
        r.min = {c.min.x - ext, c.min.y - ext, c.min.z - ext};
        r.max = {c.max.x + ext, c.max.y + ext, c.max.z + ext};
        return r;
    }

    const Grid& grid(int n, float band)
    {
        auto it = mGrids.find({n, band});
        if (it != mGrids.end()) return it->second;
        float ext = 0.f;
        for (int a = 0; a < 3; ++a) ext = std::max(ext, mRegion.max[a] - mRegion.min[a]);
        Grid g;
        g.voxel = double(ext) / n;
        // The band reaches past the contact shell (thickness + margin) by a few voxels.
        const ColliderDesc& c0 = mScene.effects.colliders[0];
        g.exteriorM = band > 0.f ? band * g.voxel
                                 : std::max(4.0 * g.voxel, double(c0.settings.detect.thickness + c0.settings.detect.margin) + 3.0 * g.voxel);
        g.interiorM = (band > 0.f ? band : 3.0) * g.voxel;
        return mGrids[{n, band}] = g;
    }

    /// Grid vs exact on points within one thickness of the surface: (rms, max) in m.
    std::pair<double, double> sdfError(const Sdf& gridSdf) const
    {
        const std::size_t n = mOpt.quick ? 5000 : 20000;
        std::mt19937_64 rng(12345);
        std::uniform_real_distribution<float> u01(0.f, 1.f);
        const Sdf& exact = *mExact[0];
        double sum = 0.0, mx = 0.0;
        std::size_t used = 0;
        for (std::size_t tries = 0; used < n && tries < 20 * n; ++tries) {
            Vec3f p;
            for (int a = 0; a < 3; ++a) p[a] = mRegion.min[a] + u01(rng) * (mRegion.max[a] - mRegion.min[a]);
            Vec3f g;
            const float phi = exact.wsValueAndGradient(p, &g);
            const float len = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
            if (!(len > 0.5f)) continue;
            const float off = (2.f * u01(rng) - 1.f) * mThickness;
            const float s = (off - phi) / len; // onto the surface, then off it along the normal
            const Vec3f q{p.x + s * g.x / len, p.y + s * g.y / len, p.z + s * g.z / len};
            const double e = double(gridSdf.wsValue(q)) - double(exact.wsValue(q));
            sum += e * e;
            mx = std::max(mx, std::fabs(e));
            ++used;
        }
        return {used ? std::sqrt(sum / double(used)) : 0.0, mx};
    }

    /// Adds the contact-point errors of `state` to (sum, count, max).
    void contactPointError(const Sdf& sdf, const Config& c, const ClothModel& model, const ClothState& state,
                           double& sum, std::size_t& count, double& mx) const
    {
        ClosestPointSettings cps;
        cps.optimizer = c.optimizer;
        cps.iterations = c.iterations;
        const ColliderDesc& c0 = mScene.effects.colliders[0];
        cps.stepSize = c0.settings.detect.search.stepSize;
        cps.tolerance = c0.settings.detect.search.tolerance;
        const int n = mOpt.quick ? 16 : 32;
        for (const Tri& t : model.rest.triangles) {
            const Vec3f& a = state.x[t[0]];
            const Vec3f& b = state.x[t[1]];
            const Vec3f& d = state.x[t[2]];
            const BoundingSphere bs = boundingSphere(a, b, d);
            if (canCull(mExact[0]->wsValue(bs.center), bs, mThickness, 1.f)) continue;
            float found = std::min({sdf.wsValue(a), sdf.wsValue(b), sdf.wsValue(d)});
            if (c.contacts != ContactSet::Vertex) {
                found = std::min({found, closestPointOnEdge(sdf, a, b, cps).phi, closestPointOnEdge(sdf, b, d, cps).phi,
                                  closestPointOnEdge(sdf, d, a, cps).phi});
            }
            if (c.contacts == ContactSet::VertexEdgeFace) found = std::min(found, closestPointOnTriangle(sdf, a, b, d, cps).phi);
            float brute = INFINITY;
            for (int i = 0; i <= n; ++i)
                for (int j = 0; i + j <= n; ++j) {
                    const float u = float(i) / n, v = float(j) / n, w = 1.f - u - v;
                    brute = std::min(brute, sdf.wsValue(Vec3f{u * a.x + v * b.x + w * d.x, u * a.y + v * b.y + w * d.y,
                                                              u * a.z + v * b.z + w * d.z}));
                }
            if (brute >= mThickness) continue; // the triangle does not reach the shell
            const double e = std::max(0.0, double(found) - double(brute));
            sum += e * e;
            mx = std::max(mx, e);
            ++count;
        }
    }

    SceneDesc sceneFor(const Config& c)
    {
        SceneDesc s = mScene;
        s.substeps = c.substeps;
        for (std::size_t i = 0; i < s.effects.colliders.size(); ++i) {
            ColliderDesc& d = s.effects.colliders[i];
            d.settings.detect.set = c.colliderContacts.empty() ? c.contacts : c.colliderContacts[i];
            d.settings.detect.search.optimizer = c.optimizer;
            d.settings.detect.search.iterations = c.iterations;
            d.settings.detect.culling = c.culling;
            d.settings.detect.warmStart = c.warmStart;
            d.settings.response = c.response;
        }
        if (c.grid > 0) {
            const Grid& g = grid(c.grid, c.band);
            ColliderSampleDesc sd;
            sd.voxelSizeM = float(g.voxel);
            sd.exteriorVoxels = float(g.exteriorM / g.voxel);
            sd.interiorVoxels = float(g.interiorM / g.voxel);
            sd.region = mRegion;
            sd.interpolation = c.sampler;
            sd.readPath = c.readPath;
            s.effects.colliders[0].sample = sd;
        }
        return s;
    }

    Metrics measure(const Config& c)
    {
        Metrics m;
        const SceneDesc s = sceneFor(c);
        if (c.grid > 0) {
            const Grid& g = grid(c.grid, c.band);
            m.voxelM = g.voxel;
            m.bandOutM = g.exteriorM;
            m.bandInM = g.interiorM;
            // The grid build as the simulation does it (sampling, then the NanoVDB copy).
            const auto tb = Clock::now();
            const SdfPtr gs = buildColliderSdf(s, 0);
            m.bakeMs = msSince(tb);
            std::tie(m.sdfRmsM, m.sdfMaxM) = sdfError(*gs);
        }
        const int repeats = mOpt.repeats > 0 ? mOpt.repeats : (mOpt.quick ? 1 : 3);
        // Short runs are timed more often (up to 5 runs while the timed total is under a budget):
        // one quick run of a small scene is at the mercy of whatever else the machine does.
        const double budgetMs = mOpt.quick ? 400.0 : 2000.0;
        double timedMs = 0.0;
        const SdfPtr usedSdf = buildColliderSdf(s, 0);
        double cpSum = 0.0;
        std::size_t cpCount = 0;
        const int samplesPerEdge = mOpt.quick ? 8 : 16;
        const int penEvery = mOpt.quick ? 10 : 5;
        struct Timed {
            double frameMs, detectMs, respondMs;
        };
        std::vector<Timed> times;
        for (int r = 0; r < repeats || (r < 5 && timedMs < budgetMs); ++r) {
            Run run(s);
            const Simulation& sim = run.simulation();
            const bool measureRun = r == 0; // the runs are deterministic: measure the first only
            const JitterMeter* jitter = measureRun ? run.jitter() : nullptr;
            const ClothModel& model = run.model();
            double stepMs = 0.0, penSum = 0.0;
            int penCount = 0;
            for (int k = 1; k <= s.frames; ++k) {
                if (interrupted()) throw InterruptedError("during the accuracy sweep");
                stepMs += 1e3 * run.step().stepSeconds;
                if (!measureRun) continue;
                bool finite = true;
                for (const Vec3f& p : sim.state.x) finite = finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
                if (!finite) {
                    m.finite = false;
                    break;
                }
                if (k % penEvery == 0 || k == s.frames) {
                    double mean = 0.0;
                    for (const SdfPtr& e : mExact) {
                        if (!e) continue;
                        const PenetrationStats p = measurePenetration(*e, model, sim.state, samplesPerEdge);
                        m.penMaxM = std::max(m.penMaxM, double(p.maxPenetration));
                        m.penVertexMaxM = std::max(m.penVertexMaxM, double(p.maxVertexPenetration));
                        mean += p.meanPenetration;
                    }
                    penSum += mean;
                    ++penCount;
                    if (k % (3 * penEvery) == 0 || k == s.frames)
                        contactPointError(*usedSdf, c, model, sim.state, cpSum, cpCount, m.contactMaxM);
                }
            }
            if (!m.finite) break;
            double detectS = 0.0, respondS = 0.0;
            for (const ColliderEffect* col : sim.colliders) {
                detectS += col->stats().detectSecondsTotal;
                respondS += col->stats().respondSecondsTotal;
            }
            times.push_back({stepMs / s.frames, 1e3 * detectS / s.frames, 1e3 * respondS / s.frames});
            timedMs += stepMs;
            if (measureRun) {
                m.penMeanM = penCount ? penSum / penCount : 0.0;
                if (jitter) m.jitterRmsM = jitter->summary().rmsNormalMotionM;
                m.finalX = sim.state.x;
                m.contactRmsM = cpCount ? std::sqrt(cpSum / double(cpCount)) : 0.0;
            }
        }
        if (!times.empty()) {
            // The median repeat, whole: its stages add up to its frame time.
            std::sort(times.begin(), times.end(), [](const Timed& a, const Timed& b) { return a.frameMs < b.frameMs; });
            const Timed& t = times[times.size() / 2];
            m.msPerFrame = t.frameMs;
            m.detectMs = std::min(t.detectMs, t.frameMs);
            m.respondMs = std::min(t.respondMs, t.frameMs - m.detectMs);
            m.solveMs = t.frameMs - m.detectMs - m.respondMs;
        }
        if (m.finite && !mMetrics.empty()) {
            const Metrics& ref = mMetrics.at(mRef.key());
            double sum = 0.0;
            for (std::size_t i = 0; i < m.finalX.size(); ++i) {
                const Vec3f d{m.finalX[i].x - ref.finalX[i].x, m.finalX[i].y - ref.finalX[i].y,
                              m.finalX[i].z - ref.finalX[i].z};
                sum += double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z;
            }
            m.solutionRmsM = m.finalX.empty() ? 0.0 : std::sqrt(sum / double(m.finalX.size()));
        }
        m.valid = m.finite && m.penMaxM <= mThickness;
        return m;
    }

    void markFront()
    {
        std::vector<Metrics*> pts;
        for (auto& [key, m] : mMetrics)
            if (m.valid) pts.push_back(&m);
        std::sort(pts.begin(), pts.end(), [](const Metrics* a, const Metrics* b) {
            return a->msPerFrame != b->msPerFrame ? a->msPerFrame < b->msPerFrame : a->solutionRmsM < b->solutionRmsM;
        });
        double best = INFINITY;
        for (Metrics* m : pts) {
            if (m->solutionRmsM < best) {
                m->onFront = true;
                best = m->solutionRmsM;
            }
        }
    }

    const AccuracyOptions& mOpt;
    std::string mPath, mName;
    SceneDesc mScene;
    std::vector<SdfPtr> mExact; ///< per collider; null: no exact reference (a grid, a moving one)
    float mThickness = 0.f;
    Config mBase, mRef;
    BBox3f mRegion;
    std::map<std::pair<int, float>, Grid> mGrids; ///< by (cells, band)
    std::map<std::string, Config> mConfigs;
    std::map<std::string, std::string> mFirstLabel;
    std::vector<std::string> mOrder;
    std::map<std::string, Metrics> mMetrics;
    std::vector<Row> mRows;
};

std::string fmtG(double v, const char* f = "%.4g")
{
    char buf[48];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}
std::string mm(double m) { return fmtG(1e3 * m, "%.3f"); }

std::string configText(const Config& c)
{
    std::string s = c.grid ? "grid " + std::to_string(c.grid) + " " + samplerName(c.sampler) : "analytic";
    if (c.grid && c.readPath != VdbReadPath::NanoVdb) s += std::string(" ") + readPathName(c.readPath);
    if (c.grid && c.band > 0.f) s += " band " + bandName(c.band);
    std::string contacts = toString(c.contacts);
    if (!c.colliderContacts.empty()) {
        contacts.clear();
        for (ContactSet k : c.colliderContacts) contacts += (contacts.empty() ? "" : " / ") + std::string(toString(k));
        contacts += " (per collider)";
    }
    s += std::string(", ") + contacts + ", " + toString(c.optimizer) + " x" + std::to_string(c.iterations) +
         (c.culling ? "" : ", no culling") + (c.warmStart ? "" : ", cold starts") + ", " + std::to_string(c.substeps) + " substeps, " + toString(c.response);
    return s;
}

// ---- the meshes part: bakeMesh (the sdfbake path) vs the exact signed distance of the mesh ----

struct MeshBakeRow {
    std::string mesh;
    std::size_t triangles = 0;
    bool watertight = false;
    std::string sign; ///< the sign method the bake used
    int cells = 0;
    double voxel = 0.0, bakeMs = 0.0;
    double rms = 0.0, max = 0.0; ///< |grid - exact|, mesh units
    std::size_t samples = 0, signErrors = 0;
};

/// Bakes `path` at each resolution and measures the grid (VdbSdf, trilinear) against MeshSdf
/// (exact point-to-triangle distance, fast-winding-number sign) on area-weighted random points of
/// the triangles moved off the surface along the face normal by up to 2 voxels either way (inside
/// the 3-voxel band, so no saturated voxel is read). Sign errors: points at least half a voxel
/// from the surface whose grid sign differs from the exact one.
std::vector<MeshBakeRow> measureMeshBakes(const std::string& path, const std::vector<int>& resolutions,
                                          std::size_t samples, bool quiet)
{
    const TriMesh mesh = loadMesh(path);
    const MeshReport report = validateMesh(mesh);
    const MeshSdf exact(mesh);
    // Area-weighted triangle choice, fixed seed: the same points at every resolution.
    std::vector<double> cdf;
    double area = 0.0;
    for (const Tri& t : mesh.triangles) {
        const Vec3f& a = mesh.positions[t[0]];
        area += 0.5 * double(length(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a)));
        cdf.push_back(area);
    }
    struct Sample {
        Vec3f onSurface, normal;
        float offset; ///< in voxels, [-2, 2]
    };
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Sample> pts;
    while (pts.size() < samples && area > 0.0) {
        const std::size_t i = std::size_t(std::lower_bound(cdf.begin(), cdf.end(), u(rng) * area) - cdf.begin());
        const Tri& t = mesh.triangles[std::min(i, mesh.triangles.size() - 1)];
        const Vec3f &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        const Vec3f n = normalizedOrZero(cross(b - a, c - a));
        if (n == Vec3f{}) continue;
        float r1 = float(u(rng)), r2 = float(u(rng));
        if (r1 + r2 > 1.f) r1 = 1.f - r1, r2 = 1.f - r2;
        pts.push_back({a + (b - a) * r1 + (c - a) * r2, n, float(4.0 * u(rng) - 2.0)});
    }
    std::vector<MeshBakeRow> rows;
    for (int cells : resolutions) {
        if (interrupted()) throw InterruptedError("during the mesh bakes");
        BakeSettings bs;
        bs.resolution = cells;
        const auto t0 = Clock::now();
        const BakeResult baked = bakeMesh(mesh, bs, path);
        MeshBakeRow row;
        row.bakeMs = msSince(t0);
        row.mesh = fs::path(path).stem().string();
        row.triangles = mesh.triangles.size();
        row.watertight = report.isWatertight();
        row.sign = toString(baked.signUsed);
        row.cells = cells;
        row.voxel = baked.voxelSize;
        const VdbSdf grid(baked.grid);
        double sum = 0.0;
        for (const Sample& s : pts) {
            const Vec3f p = s.onSurface + s.normal * (s.offset * float(row.voxel));
            const double e = double(exact.wsValue(p));
            const double g = double(grid.wsValue(p));
            sum += (g - e) * (g - e);
            row.max = std::max(row.max, std::fabs(g - e));
            if (std::fabs(e) >= 0.5 * row.voxel && (g < 0.0) != (e < 0.0)) ++row.signErrors;
        }
        row.samples = pts.size();
        row.rms = pts.empty() ? 0.0 : std::sqrt(sum / double(pts.size()));
        if (!quiet) {
            std::fprintf(stderr, "sdfcloth bench accuracy: mesh %s at %d cells: RMS %.3g voxels, bake %.0f ms\n",
                         row.mesh.c_str(), cells, row.rms / row.voxel, row.bakeMs);
        }
        rows.push_back(row);
    }
    return rows;
}

std::string defaultMeshDir()
{
#ifdef SDFCLOTH_DATA_DIR
    return (fs::path(SDFCLOTH_DATA_DIR).parent_path().parent_path() / "shared" / "data" / "meshes").string();
#else
    return "";
#endif
}

std::vector<std::string> defaultScenes()
{
#ifdef SDFCLOTH_DATA_DIR
    const fs::path d = fs::path(SDFCLOTH_DATA_DIR) / "scenes";
    return {(d / "drape-sphere.json").string(), (d / "hard-box-edge.json").string(), (d / "hard-cone.json").string(),
            (d / "drag-plane.json").string()};
#else
    throw ValueError("bench accuracy: name the scene files (this build has no default data folder)");
#endif
}

} // namespace

int benchAccuracy(const AccuracyOptions& o, const std::function<void(const std::string&)>& checkOutput)
{
    checkOutput(o.output);
    const std::vector<std::string> scenes = o.scenes.empty() ? defaultScenes() : o.scenes;
    std::error_code ec;
    fs::create_directory(o.output, ec);
    if (ec && !fs::is_directory(o.output)) throw IoError(o.output + ": cannot create the output folder: " + ec.message());

    const auto t0 = Clock::now();
    std::vector<std::unique_ptr<SceneBench>> benches;
    for (const std::string& path : scenes) {
        benches.push_back(std::make_unique<SceneBench>(o, path));
        benches.back()->run();
    }

    std::string csv = "scene,knob,value,grid_cells,voxel_m,sampler,read_path,band_voxels,band_exterior_m,band_interior_m,"
                      "contacts,optimizer,iterations,culling,warm_start,substeps,response,ms_per_frame,detect_ms,respond_ms,"
                      "solve_ms,bake_ms,sdf_rms_m,sdf_max_m,sdf_rms_voxels,sdf_max_voxels,pen_max_m,"
                      "pen_mean_m,pen_vertex_max_m,contact_rms_m,contact_max_m,solution_rms_m,jitter_rms_m,finite,valid,"
                      "on_front,frames\n";
    std::string md = "# sdfcloth bench accuracy\n\n";
    if (!o.commandLine.empty()) md += "`" + o.commandLine + "`\n\n";
    md += "Time: solver ms per frame, median of " +
          std::to_string(o.repeats > 0 ? o.repeats : (o.quick ? 1 : 3)) +
          " run(s). Solution error: RMS vertex distance of the last frame from the reference run. Max pen: "
          "true-surface penetration (exact solids vs dense triangle samples), max over the run. SDF error: grid "
          "vs exact value within one thickness of the surface. Contact point: on triangles within the contact "
          "shell, how much higher the lowest phi the run's contact set and search find is than a dense "
          "barycentric sampling's (same field). A run is valid when it stays finite and its max "
          "penetration is within the contact thickness; the Pareto front is the valid runs no other valid run "
          "beats in both time and solution error.\n\n";
    std::string presetSummary;
    for (const auto& b : benches) {
        const SceneDesc& s = b->scene();
        md += "## " + b->name() + "\n\n" + s.description + "\n\n" + std::to_string(s.frames) + " frames; thickness " +
              mm(b->thickness()) + " mm. Baseline: " + configText(b->base()) + ". Reference: " +
              configText(b->reference()) + ".\n\n";
        std::string knob;
        for (const Row& r : b->rows()) {
            const Metrics& m = b->metrics(r.key);
            const Config& c = r.config;
            const double vox = m.voxelM > 0 ? m.voxelM : 0.0;
            char line[1024];
            std::snprintf(line, sizeof line,
                          "%s,%s,\"%s\",%d,%.6g,%s,%s,%s,%.6g,%.6g,%s,%s,%d,%d,%d,%d,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
                          "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d,%d\n",
                          b->name().c_str(), r.knob.c_str(), r.value.c_str(), c.grid, vox, samplerName(c.sampler),
                          c.grid ? readPathName(c.readPath) : "-", c.grid ? bandName(c.band).c_str() : "-",
                          m.bandOutM, m.bandInM, toString(c.contacts), toString(c.optimizer), c.iterations,
                          int(c.culling), int(c.warmStart), c.substeps, toString(c.response), m.msPerFrame, m.detectMs, m.respondMs,
                          m.solveMs, m.bakeMs, m.sdfRmsM, m.sdfMaxM,
                          vox > 0 ? m.sdfRmsM / vox : 0.0, vox > 0 ? m.sdfMaxM / vox : 0.0, m.penMaxM, m.penMeanM,
                          m.penVertexMaxM, m.contactRmsM, m.contactMaxM, m.solutionRmsM, m.jitterRmsM, int(m.finite), int(m.valid), int(m.onFront),
                          s.frames);
            csv += line;
            if (r.knob != knob) {
                knob = r.knob;
                md += "\n### " + b->name() + ": " + knob + "\n\n| " + knob +
                      " | ms/frame | detect / respond / solve (ms) | solution RMS (mm) | max pen (mm) | vertex pen (mm) | contact point RMS / max (mm) | "
                      "SDF RMS (mm / voxels) | SDF max (mm / voxels) | bake (ms) | jitter RMS (m) | valid | front |\n"
                      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
            }
            const std::string sdfRms = vox > 0 ? mm(m.sdfRmsM) + " / " + fmtG(m.sdfRmsM / vox, "%.3f") : "exact";
            const std::string sdfMax = vox > 0 ? mm(m.sdfMaxM) + " / " + fmtG(m.sdfMaxM / vox, "%.3f") : "exact";
            const std::string value =
                r.knob == "band" ? r.value + ": " + mm(m.bandOutM) + " / " + mm(m.bandInM) + " mm" : r.value;
            md += "| " + value + " | " + fmtG(m.msPerFrame, "%.2f") + " | " + fmtG(m.detectMs, "%.2f") + " / " +
                  fmtG(m.respondMs, "%.2f") + " / " + fmtG(m.solveMs, "%.2f") + " | " +
                  (m.finite ? mm(m.solutionRmsM) : "diverged") + " | " + mm(m.penMaxM) + " | " + mm(m.penVertexMaxM) +
                  " | " + mm(m.contactRmsM) + " / " + mm(m.contactMaxM) + " | " + sdfRms + " | " + sdfMax + " | " + (vox > 0 ? fmtG(m.bakeMs, "%.1f") : "-") + " | " +
                  (m.jitterRmsM >= 0 ? sci(m.jitterRmsM) : "-") + " | " + (m.valid ? "yes" : "no") + " | " +
                  (m.onFront ? "yes" : "") + " |\n";
        }
        // The front, fastest first.
        struct F {
            const Row* row;
            const Metrics* m;
        };
        std::vector<F> front;
        std::map<std::string, bool> seen;
        for (const Row& r : b->rows()) {
            const Metrics& m = b->metrics(r.key);
            if (m.onFront && !seen[r.key]) {
                seen[r.key] = true;
                front.push_back({&r, &m});
            }
        }
        std::sort(front.begin(), front.end(), [](const F& a, const F& c) { return a.m->msPerFrame < c.m->msPerFrame; });
        md += "\n### " + b->name() + ": Pareto front (time vs solution error)\n\n| run | settings | ms/frame | "
              "solution RMS (mm) | max pen (mm) |\n|---|---|---|---|---|\n";
        for (const F& f : front) {
            md += "| " + f.row->knob + " " + f.row->value + " | " + configText(f.row->config) + " | " +
                  fmtG(f.m->msPerFrame, "%.2f") + " | " + mm(f.m->solutionRmsM) + " | " + mm(f.m->penMaxM) + " |\n";
        }
        md += "\n### " + b->name() + ": presets\n\n| preset | settings | ms/frame | solution RMS (mm) | max pen (mm) | "
              "front time at that error (ms) | time / front | on the front (within 10%) |\n|---|---|---|---|---|---|---|---|\n";
        for (const Row& r : b->rows()) {
            if (r.knob != "preset") continue;
            const Metrics& m = b->metrics(r.key);
            const double ft = b->frontTimeAt(m.solutionRmsM);
            const double ratio = std::isfinite(ft) && ft > 0 ? m.msPerFrame / ft : INFINITY;
            const bool ok = m.valid && ratio <= 1.10;
            md += "| " + r.value + " | " + configText(r.config) + " | " + fmtG(m.msPerFrame, "%.2f") + " | " +
                  mm(m.solutionRmsM) + " | " + mm(m.penMaxM) + " | " + (std::isfinite(ft) ? fmtG(ft, "%.2f") : "-") +
                  " | " + (std::isfinite(ratio) ? fmtG(ratio, "%.2f") : "-") + " | " +
                  (!m.valid ? "no (not valid)" : m.onFront ? "yes (on it)" : ok ? "yes (within 10%)" : "no") + " |\n";
            presetSummary += b->name() + " " + r.value + ": " + fmtG(m.msPerFrame, "%.2f") + " ms/frame, error " +
                             mm(m.solutionRmsM) + " mm, " +
                             (!m.valid ? "not valid" : m.onFront ? "on the front" : ok ? "within 10% of the front" : "off the front (" + fmtG(ratio, "%.2f") + "x)") + "\n";
        }
        md += "\n";
    }
    if (o.meshes) {
        const std::string dir = o.meshDir.empty() ? defaultMeshDir() : o.meshDir;
        const std::vector<std::string> names{"stanford-bunny", "fandisk", "teapot"};
        const std::vector<int> res = o.quick ? std::vector<int>{32, 64} : std::vector<int>{64, 128, 256};
        md += "## Baked meshes vs exact distance\n\n";
        if (dir.empty() || !fs::is_directory(dir)) {
            const std::string why = "mesh part skipped: " + (dir.empty() ? std::string("no mesh folder") : dir) +
                                    " not found (the team meshes live in ../shared/data/meshes; --mesh-dir names another)";
            md += why + ".\n\n";
            std::fprintf(stderr, "sdfcloth bench accuracy: %s\n", why.c_str());
        } else {
            md += "`bakeMesh` (the sdfbake path, default 3 + 3 voxel band, sign auto) at N cells along the longest "
                  "axis, read trilinearly through VdbSdf, against `MeshSdf` (exact point-to-triangle distance, "
                  "fast-winding-number sign) on " + std::to_string(o.quick ? 4000 : 20000) +
                  " area-weighted random surface points moved along the face normal by up to 2 voxels either way. "
                  "Errors in mesh units (mm when the mesh is in metres: the bunny) and in voxels; sign errors: points "
                  "at least half a voxel off the surface whose grid sign differs from the exact one.\n\n"
                  "| mesh | triangles | watertight | sign | cells | voxel | RMS error | max error | RMS (voxels) | "
                  "max (voxels) | sign errors | bake (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
            std::string mcsv = "mesh,triangles,watertight,sign,cells,voxel,rms,max,rms_voxels,max_voxels,samples,"
                               "sign_errors,bake_ms\n";
            for (const std::string& n : names) {
                const fs::path file = fs::path(dir) / (n + ".obj");
                if (!fs::is_regular_file(file)) {
                    md += "| " + n + " | missing (" + file.string() + ") |||||||||||\n";
                    continue;
                }
                for (const MeshBakeRow& r : measureMeshBakes(file.string(), res, o.quick ? 4000 : 20000, o.quiet)) {
                    char line[512];
                    std::snprintf(line, sizeof line, "%s,%zu,%d,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%zu,%.6g\n",
                                  r.mesh.c_str(), r.triangles, int(r.watertight), r.sign.c_str(), r.cells, r.voxel,
                                  r.rms, r.max, r.rms / r.voxel, r.max / r.voxel, r.samples, r.signErrors, r.bakeMs);
                    mcsv += line;
                    md += "| " + r.mesh + " | " + std::to_string(r.triangles) + " | " + (r.watertight ? "yes" : "no") +
                          " | " + r.sign + " | " + std::to_string(r.cells) + " | " + fmtG(r.voxel, "%.3g") + " | " +
                          fmtG(r.rms, "%.3g") + " | " + fmtG(r.max, "%.3g") + " | " + fmtG(r.rms / r.voxel, "%.3f") +
                          " | " + fmtG(r.max / r.voxel, "%.3f") + " | " + std::to_string(r.signErrors) + " | " +
                          fmtG(r.bakeMs, "%.0f") + " |\n";
                }
            }
            md += "\n";
            writeFileAtomically((fs::path(o.output) / "meshes.csv").string(), mcsv);
        }
    }
    const double wallS = msSince(t0) / 1e3;
    md += "Sweep wall time " + fmtG(wallS, "%.1f") + " s.\n";
    writeFileAtomically((fs::path(o.output) / "report.csv").string(), csv);
    writeFileAtomically((fs::path(o.output) / "report.md").string(), md);

    const std::string note = drawWithPython("plot_accuracy.py", {o.output}, "report/*.png");
    if (!note.empty()) std::fprintf(stderr, "sdfcloth bench accuracy: %s\n", note.c_str());
    if (!o.quiet) {
        std::printf("sdfcloth bench accuracy: %zu scene%s in %.1f s -> %s\n%s", benches.size(),
                    benches.size() == 1 ? "" : "s", wallS, o.output.c_str(), presetSummary.c_str());
    }
    return kExitOk;
}

} // namespace sdfcloth::cli
