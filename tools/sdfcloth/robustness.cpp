#include "robustness.h"

#include "cli_common.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/json_reader.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/mesh_sdf.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/sim/penetration.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/csv.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace fs = std::filesystem;

namespace sdfcloth::cli {

namespace {

/// A case file or a scene it names is invalid: exit 2 (kExitUsage), not 1.
class CaseFileError : public FormatError {
public:
    using FormatError::FormatError;
};

// Defaults of the thresholds (docs/robustness.md). A case may override one only with a reason.
constexpr double kPenetrationExtraVoxels = 0.5; // bound = thickness + this many voxels
constexpr double kDriftPercent = 1.0;           // energy gained over the rest window, % of M g H
constexpr double kJitterThicknessFraction = 0.1; // RMS normal motion per frame, x thickness
constexpr double kJitterGrowth = 1.1;           // late window jitter <= early window x this
// Asserted for the kinds that model a shot (drape, sweep): cloth does not stretch like rubber,
// gains no energy it was not given, and settles when damped.
constexpr double kStrainP99 = 0.05;             // per-frame 99th percentile of edge strain, max over frames
constexpr double kStrainMax = 0.15;             // largest edge strain of the run
constexpr double kEnergyGainPercent = 1.0;      // max_t E(t) - E(0), % of E(0) (static colliders only)
constexpr double kSettleSpeedMPerS = 0.01;      // fastest vertex after windows.settle (damped scenes)
constexpr double kMinLag1 = -0.2;               // contact normal motion's lag-1 correlation, rest window
// Culling audit (edge and face contacts with culling on): of the elements whose centre lies
// farther from the exact surface than their bounding radius plus the shell, this share at
// least must be culled; and culling may drop no contact that detection without it finds.
constexpr double kMinCulledFarShare = 0.9;
constexpr int kCullAuditEvery = 5;              // frames between audits (each costs two detections)
constexpr int kSkipped = 77;                    // ctest SKIP_RETURN_CODE

struct Thresholds {
    double penetrationExtraVoxels = kPenetrationExtraVoxels;
    double driftPercent = kDriftPercent;
    double jitterThicknessFraction = kJitterThicknessFraction;
    double jitterGrowth = kJitterGrowth;
    std::optional<double> minYM; ///< m: every vertex must stay above (no default: per scene)
    double strainP99 = kStrainP99, strainMax = kStrainMax;
    double energyGainPercent = kEnergyGainPercent;
    double settleSpeedMPerS = kSettleSpeedMPerS;
    double minLag1 = kMinLag1;
    double culledFarShare = kMinCulledFarShare;
};

/// Kinds whose strain, energy, settling and lag-1 bounds are asserted (the others report them).
bool shotKind(const std::string& kind) { return kind == "drape" || kind == "sweep"; }

struct Bake {
    std::size_t collider = 0;
    std::string mesh; ///< resolved
    float scale = 1.f;
    Vec3f translate{};
    double voxelSizeM = 0.0;
    float exteriorVoxels = 3.f, interiorVoxels = 3.f;
};

struct Case {
    std::string name, what, scene, kind;
    std::optional<Bake> bake;
    std::optional<double> restS, penetrationFromS, strainFromS, settleS;
    std::optional<QualityPreset> quality;
    std::optional<std::pair<double, double>> early, late;
    std::size_t jitterCollider = 0;
    int samplesPerEdge = 8, measureEvery = 1;
    Thresholds thresholds;
    std::vector<std::string> labels;
    bool expectFail = false;
    std::string reason;
};

// ---- strict case-file parsing ---------------------------------------------------------------

/// The case file's reader: the scene parser's (scene/json_reader.h), so its messages read the
/// same; loadCases turns what it throws into a CaseFileError.
struct CaseParser : JsonReader {
    using JsonReader::JsonReader;

    [[noreturn]] void fail(const std::string& path, const std::string& what) const { valueError(path, what); }
    std::string path(const Json& v, const std::string& p) const
    {
        const fs::path f(string(v, p));
        return (f.is_absolute() ? f : fs::path(baseDir()) / f).lexically_normal().string();
    }
    std::pair<double, double> window(const Json& v, const std::string& p) const
    {
        if (!v.is_array() || v.size() != 2) fail(p, "must be [start, end] in s");
        const double a = numberIn(v[0], p + "[0]", 0, 1e9), b = numberIn(v[1], p + "[1]", 0, 1e9);
        if (!(b > a)) fail(p, "end must be after start");
        return {a, b};
    }

    Case parseCase(const Json& c, const std::string& p) const
    {
        checkKeys(c, p, {"name", "what", "scene", "kind", "bake", "windows", "jitter_collider", "measure", "thresholds",
                    "threshold_reasons", "labels", "expect", "reason", "quality"});
        Case k;
        for (const char* req : {"name", "what", "scene", "kind"})
            require(c, p, req);
        k.name = string(c["name"], p + ".name");
        if (k.name.empty() || k.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-.") != std::string::npos)
            fail(p + ".name", "must be lower-case letters, digits, '-' and '.', got '" + k.name + "'");
        k.what = string(c["what"], p + ".what");
        k.scene = path(c["scene"], p + ".scene");
        k.kind = string(c["kind"], p + ".kind");
        static const std::set<std::string> kinds = {"resting", "impact", "recovery", "squeeze", "long", "stability", "drape", "sweep"};
        if (!kinds.count(k.kind))
            fail(p + ".kind", "must be resting, impact, recovery, squeeze, long, stability, drape or sweep, got '" + k.kind + "'");
        if (c.contains("quality")) {
            const std::string q = string(c["quality"], p + ".quality");
            try {
                k.quality = qualityPresetFromString(q);
            } catch (const Error&) {
                fail(p + ".quality", "must be draft, production or hero, got '" + q + "'");
            }
        }
        if (c.contains("bake")) {
            const Json& b = c["bake"];
            const std::string q = p + ".bake";
            checkKeys(b, q, {"collider", "mesh", "scale", "translate", "voxel_size", "exterior_voxels", "interior_voxels"});
            Bake d;
            require(b, q, "mesh");
            require(b, q, "voxel_size");
            d.mesh = path(b["mesh"], q + ".mesh");
            d.voxelSizeM = numberIn(b["voxel_size"], q + ".voxel_size", 1e-6, 1e3);
            if (b.contains("collider")) d.collider = std::size_t(integer(b["collider"], q + ".collider", 0, 1000000));
            if (b.contains("scale")) d.scale = float(numberIn(b["scale"], q + ".scale", 1e-9, 1e9));
            if (b.contains("translate")) {
                const Json& t = b["translate"];
                if (!t.is_array() || t.size() != 3) fail(q + ".translate", "must be [x, y, z] in m");
                for (int a = 0; a < 3; ++a) d.translate[a] = float(numberIn(t[a], q + ".translate", -1e9, 1e9));
            }
            if (b.contains("exterior_voxels")) d.exteriorVoxels = float(numberIn(b["exterior_voxels"], q + ".exterior_voxels", 1, 1000));
            if (b.contains("interior_voxels")) d.interiorVoxels = float(numberIn(b["interior_voxels"], q + ".interior_voxels", 1, 1000));
            k.bake = d;
        }
        if (c.contains("windows")) {
            const Json& w = c["windows"];
            const std::string q = p + ".windows";
            checkKeys(w, q, {"rest", "penetration", "early", "late", "strain", "settle"});
            if (w.contains("rest")) k.restS = numberIn(w["rest"], q + ".rest", 0, 1e9);
            if (w.contains("strain")) k.strainFromS = numberIn(w["strain"], q + ".strain", 0, 1e9);
            if (w.contains("settle")) k.settleS = numberIn(w["settle"], q + ".settle", 0, 1e9);
            if (w.contains("penetration")) k.penetrationFromS = numberIn(w["penetration"], q + ".penetration", 0, 1e9);
            if (w.contains("early")) k.early = window(w["early"], q + ".early");
            if (w.contains("late")) k.late = window(w["late"], q + ".late");
            if (k.early.has_value() != k.late.has_value()) fail(q, "early and late come together");
        }
        if (c.contains("jitter_collider")) k.jitterCollider = std::size_t(integer(c["jitter_collider"], p + ".jitter_collider", 0, 1000000));
        if (c.contains("measure")) {
            const Json& m = c["measure"];
            checkKeys(m, p + ".measure", {"samples_per_edge", "every"});
            if (m.contains("samples_per_edge")) k.samplesPerEdge = int(integer(m["samples_per_edge"], p + ".measure.samples_per_edge", 1, 64));
            if (m.contains("every")) k.measureEvery = int(integer(m["every"], p + ".measure.every", 1, 1000000));
        }
        std::set<std::string> overridden;
        if (c.contains("thresholds")) {
            const Json& t = c["thresholds"];
            const std::string q = p + ".thresholds";
            checkKeys(t, q, {"penetration_extra_voxels", "drift_percent", "jitter_thickness_fraction", "jitter_growth", "min_y_m",
                        "strain_p99", "strain_max", "energy_gain_percent", "settle_speed", "min_lag1", "culled_far_share"});
            Thresholds& h = k.thresholds;
            for (auto it = t.begin(); it != t.end(); ++it) overridden.insert(it.key());
            if (t.contains("penetration_extra_voxels")) h.penetrationExtraVoxels = numberIn(t["penetration_extra_voxels"], q + ".penetration_extra_voxels", 0, 1e6);
            if (t.contains("drift_percent")) h.driftPercent = numberIn(t["drift_percent"], q + ".drift_percent", 0, 1e6);
            if (t.contains("jitter_thickness_fraction")) h.jitterThicknessFraction = numberIn(t["jitter_thickness_fraction"], q + ".jitter_thickness_fraction", 0, 1e6);
            if (t.contains("jitter_growth")) h.jitterGrowth = numberIn(t["jitter_growth"], q + ".jitter_growth", 1, 1e6);
            if (t.contains("min_y_m")) h.minYM = numberIn(t["min_y_m"], q + ".min_y_m", -1e9, 1e9);
            if (t.contains("strain_p99")) h.strainP99 = numberIn(t["strain_p99"], q + ".strain_p99", 0, 1e6);
            if (t.contains("strain_max")) h.strainMax = numberIn(t["strain_max"], q + ".strain_max", 0, 1e6);
            if (t.contains("energy_gain_percent")) h.energyGainPercent = numberIn(t["energy_gain_percent"], q + ".energy_gain_percent", 0, 1e6);
            if (t.contains("settle_speed")) h.settleSpeedMPerS = numberIn(t["settle_speed"], q + ".settle_speed", 0, 1e6);
            if (t.contains("min_lag1")) h.minLag1 = numberIn(t["min_lag1"], q + ".min_lag1", -1, 1);
            if (t.contains("culled_far_share")) h.culledFarShare = numberIn(t["culled_far_share"], q + ".culled_far_share", 0, 1);
        }
        overridden.erase("min_y_m"); // a scene's own geometry, not a loosened default
        std::set<std::string> reasons;
        if (c.contains("threshold_reasons")) {
            const Json& r = c["threshold_reasons"];
            if (!r.is_object()) fail(p + ".threshold_reasons", "must be an object");
            for (auto it = r.begin(); it != r.end(); ++it) {
                if (!overridden.count(it.key())) fail(p + ".threshold_reasons." + it.key(), "gives a reason for a threshold the case does not override");
                if (string(it.value(), p + ".threshold_reasons." + it.key()).empty()) fail(p + ".threshold_reasons." + it.key(), "is empty");
                reasons.insert(it.key());
            }
        }
        for (const std::string& o : overridden)
            if (!reasons.count(o)) fail(p + ".thresholds." + o, "overrides a default without a reason (threshold_reasons." + o + ")");
        if (c.contains("labels")) {
            const Json& l = c["labels"];
            if (!l.is_array()) fail(p + ".labels", "must be an array of strings");
            for (std::size_t i = 0; i < l.size(); ++i) {
                const std::string s = string(l[i], p + ".labels[" + std::to_string(i) + "]");
                if (s != "shared" && s != "slice")
                    fail(p + ".labels[" + std::to_string(i) + "]", "unknown label '" + s + "' (shared, slice)");
                k.labels.push_back(s);
            }
        }
        if (c.contains("expect")) {
            const std::string e = string(c["expect"], p + ".expect");
            if (e != "pass" && e != "fail") fail(p + ".expect", "must be \"pass\" or \"fail\", got '" + e + "'");
            k.expectFail = e == "fail";
        }
        if (c.contains("reason")) k.reason = string(c["reason"], p + ".reason");
        if (k.expectFail && k.reason.empty()) fail(p + ".reason", "an expected failure needs a reason");
        if (!k.expectFail && c.contains("reason")) fail(p + ".reason", "only for \"expect\": \"fail\"");
        return k;
    }
};

std::vector<Case> loadCases(const std::string& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) throw CaseFileError(file + ": cannot read the case file");
    std::stringstream ss;
    ss << in.rdbuf();
    try {
        const Json doc = parseJsonDocument(ss.str(), file, kSceneMaxDepth);
        const CaseParser p(file, fs::path(file).parent_path().string());
        p.checkKeys(doc, "", {"version", "description", "cases"});
        p.opt(doc, "", "version", [&](const Json& v, const std::string& q) {
            if (p.integer(v, q, 0, 1'000'000) != 1) p.fail(q, "must be 1");
        });
        const Json& cases = p.requireArray(p.require(doc, "", "cases"), "cases");
        if (cases.empty()) p.fail("cases", "must not be empty");
        std::vector<Case> out;
        std::set<std::string> names;
        for (std::size_t i = 0; i < cases.size(); ++i) {
            const std::string path = jsonChild("cases", i);
            out.push_back(p.parseCase(cases[i], path));
            if (!names.insert(out.back().name).second) p.fail(path + ".name", "'" + out.back().name + "' is used twice");
        }
        return out;
    } catch (const CaseFileError&) {
        throw;
    } catch (const Error& e) {
        throw CaseFileError(e.what());
    }
}

std::string readText(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CaseFileError(path + ": cannot read the scene");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The case's scene; with a bake, collider `bake.collider`'s sdf becomes {"vdb": vdbPath}
/// (the scene file names the grid `sdfbake` would write beside it, which need not exist).
SceneDesc caseScene(const Case& c, const std::string& vdbPath)
{
    std::string text = readText(c.scene);
    if (c.bake) {
        Json doc;
        try {
            doc = parseJsonDocument(text, c.scene, kSceneMaxDepth);
        } catch (const Error& e) {
            throw CaseFileError(e.what());
        }
        Json* col = nullptr;
        if (doc.contains("effects") && doc["effects"].contains("colliders") && doc["effects"]["colliders"].is_array() &&
            c.bake->collider < doc["effects"]["colliders"].size())
            col = &doc["effects"]["colliders"][c.bake->collider];
        if (!col || !col->contains("sdf") || !(*col)["sdf"].contains("vdb"))
            throw CaseFileError(c.scene + ": effects.colliders[" + std::to_string(c.bake->collider) +
                                "].sdf.vdb: the case bakes into this collider, which must be a vdb collider");
        (*col)["sdf"] = Json{{"vdb", vdbPath}};
        text = doc.dump();
    }
    try {
        return parseScene(text, fs::path(c.scene).parent_path().string(), c.scene);
    } catch (const Error& e) {
        throw CaseFileError(e.what());
    }
}

TriMesh loadBakeMesh(const Bake& b)
{
    TriMesh m = loadMesh(b.mesh);
    for (Vec3f& p : m.positions) p = p * b.scale + b.translate;
    return m;
}

// ---- running one case -----------------------------------------------------------------------

struct Result {
    const Case* c = nullptr;
    bool skipped = false;
    std::string skipWhy;
    int frames = 0, framesRun = 0;
    std::size_t nonFinite = 0;
    int firstBadFrame = -1;
    // Penetration: the collider whose max / bound is largest.
    bool penMeasured = false;
    double penM = 0.0, boundM = 0.0, voxelM = 0.0; // voxelM 0: analytic (no grid)
    std::size_t penCollider = 0;
    std::size_t through = 0; // max over frames of vertices below min_y_m
    std::optional<double> driftPercent;
    std::optional<double> jitterM, jitterBoundM;
    std::optional<double> jitterEarlyM, jitterLateM;
    // Lag-1 correlation of the normal motion (sim/jitter.h): < 0 it reverses (jitter), > 0 creep.
    std::optional<double> jitterLag1, jitterEarlyLag1, jitterLateLag1;
    // Strain of the model's edges from the positions, every frame: the largest per-frame 99th
    // percentile (from windows.strain on) and the largest single strain of the run.
    double strainP99 = 0.0, strainMax = 0.0;
    // Mechanical energy (kinetic from the solver's velocities, gravitational from y = 0):
    // the most it rose above its start, as a % of the start; not asserted with drivers.
    std::optional<double> energyGainPercent;
    bool driven = false;
    // Fastest vertex from the written positions (|x_k - x_{k-1}| / dt), and free fall from the
    // cloth's highest start point to its lowest point of the run.
    double maxSpeedMPerS = 0.0, freeFallMPerS = 0.0;
    std::optional<double> settleSpeedMPerS; ///< fastest vertex from windows.settle on
    // Culling audits (fresh detectors: no holds), summed over the audited frames and colliders:
    // element checks farther than their radius plus the shell from the exact surface, those
    // culled, and contacts of detection without culling that the culled one lacks, adds or
    // answers differently.
    std::size_t cullFar = 0, cullFarCulled = 0, cullMissed = 0, cullAudits = 0;
    double wallS = 0.0, bakeS = 0.0;
    std::vector<std::string> failures;
    bool passed() const { return failures.empty(); }
    bool asExpected() const { return skipped || passed() != c->expectFail; }
};

double seconds(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string num(double v, const char* f = "%.3g")
{
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

/// Pooled RMS of the jitter steps whose time lies in [a, b].
std::optional<double> pooledJitter(const JitterMeter& j, double a, double b)
{
    double sum = 0.0;
    std::size_t n = 0;
    for (const JitterStep& s : j.steps()) {
        if (s.timeS < a - 1e-9 || s.timeS > b + 1e-9 || s.motionSamples == 0) continue;
        sum += s.rmsNormalMotionM * s.rmsNormalMotionM * double(s.motionSamples);
        n += s.motionSamples;
    }
    if (n == 0) return std::nullopt;
    return std::sqrt(sum / double(n));
}

Result runCase(const Case& c, double framesScale, const std::string& outDir, ProgressBar& bar,
               const ProgressCallback& progress, const std::string& stagePrefix)
{
    Result r;
    r.c = &c;
    const auto t0 = std::chrono::steady_clock::now();
    if (c.bake && !fs::exists(c.bake->mesh)) {
        r.skipped = true;
        r.skipWhy = c.bake->mesh + " is missing (the shared team meshes, ../shared/data/meshes)";
        return r;
    }
    std::string vdbPath;
    SdfPtr bakedExact;
    if (c.bake) {
        // Baked here with the library's API, so the suite needs no sdfbake step.
        const TriMesh mesh = loadBakeMesh(*c.bake);
        BakeSettings bs;
        bs.voxelSize = c.bake->voxelSizeM;
        bs.exteriorBandVoxels = c.bake->exteriorVoxels;
        bs.interiorBandVoxels = c.bake->interiorVoxels;
        const BakeResult baked = sdfcloth::bakeMesh(mesh, bs, c.bake->mesh);
        vdbPath = fs::absolute(fs::path(outDir) / (c.name + ".vdb")).lexically_normal().string();
        writeVdb(vdbPath, {baked.grid});
        bakedExact = std::make_shared<MeshSdf>(mesh);
        r.bakeS = seconds(t0);
    }
    SceneDesc scene = caseScene(c, vdbPath);
    if (c.quality) applyQualityPreset(scene, *c.quality, true);
    r.frames = std::max(1, int(std::lround(scene.frames * framesScale)));
    scene.frames = r.frames;
    const double ts = framesScale; // window times scale with the run
    const double dt = scene.frameDtS();

    Run run(scene);
    const Simulation& sim = run.simulation();
    const ClothModel& model = run.model();
    const std::size_t nv = model.vertexCount();
    const Vec3f g = scene.effects.gravity ? scene.effects.gravity->accelerationMPerS2 : Vec3f{};

    // Exact surfaces, per collider: the shape without "sample", the bake's mesh, or none.
    struct Exact {
        SdfPtr sdf;
        double voxel = 0.0, thickness = 0.0;
    };
    std::vector<Exact> exact(sim.colliders.size());
    for (std::size_t i = 0; i < exact.size(); ++i) {
        const ColliderDesc& cd = scene.effects.colliders[i];
        exact[i].thickness = cd.settings.detect.thickness;
        if (const auto* vdb = dynamic_cast<const VdbSdf*>(&sim.colliders[i]->sdf())) exact[i].voxel = vdb->voxelSize();
        if (c.bake && c.bake->collider == i) exact[i].sdf = bakedExact;
        else if (!std::holds_alternative<VdbColliderDesc>(cd.shape)) {
            SceneDesc s = scene;
            s.effects.colliders[i].sample.reset();
            exact[i].sdf = buildColliderSdf(s, i);
        }
    }
    if (c.jitterCollider >= sim.colliders.size() && (c.restS || c.early))
        throw CaseFileError(c.name + ": jitter_collider " + std::to_string(c.jitterCollider) + " is not a collider of " + c.scene);

    // M: the free vertices' mass; H: the rest bounding box diagonal.
    double M = 0.0;
    BBox3f rest;
    for (std::size_t v = 0; v < nv; ++v) {
        if (model.invMass[v] > 0.f) M += model.mass[v];
        rest.expand(model.rest.positions[v]);
    }
    const Vec3f ext = rest.extent();
    const double H = std::sqrt(double(ext.x) * ext.x + double(ext.y) * ext.y + double(ext.z) * ext.z);
    const double gMag = std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z);

    std::unique_ptr<JitterMeter> jitter;
    if ((c.restS || c.early) && !sim.colliders.empty()) {
        JitterSettings js;
        js.startTimeS = c.restS ? *c.restS * ts : c.early->first * ts;
        jitter = std::make_unique<JitterMeter>(nv, *sim.colliders[c.jitterCollider], js);
        jitter->observe(sim.state, 0);
    }
    const double penFrom = c.penetrationFromS.value_or(0.0) * ts;
    const double strainFrom = c.strainFromS.value_or(0.0) * ts;
    // Energy is only bounded by its start where nothing drives the cloth.
    for (const ColliderDesc& cd : scene.effects.colliders) r.driven = r.driven || cd.motion.size() > 1;
    r.driven = r.driven || !scene.effects.kinematicPins.empty() || scene.effects.wind.has_value();
    std::vector<float> restLength(model.edges.size()), strains(model.edges.size());
    for (std::size_t e = 0; e < model.edges.size(); ++e)
        restLength[e] = length(model.rest.positions[model.edges[e][0]] - model.rest.positions[model.edges[e][1]]);
    std::vector<Vec3f> xLast = sim.state.x;
    float yTop = -INFINITY, yLow = INFINITY;
    for (const Vec3f& x : sim.state.x) yTop = std::max(yTop, x.y);
    const FrameMetrics m0 = run.last();
    const double e0 = m0.kineticEnergy + m0.potentialEnergy;
    double eMax = e0;
    std::optional<double> eStart;
    double eEnd = 0.0;
    std::vector<double> penMax(exact.size(), 0.0);
    ClothState local;

    // The culling audit of collider i on the positions in local.x (in its frame): fresh
    // detectors with and without culling on the same positions; the far elements measured on
    // the exact surface.
    std::vector<Vec3f> centers;
    std::vector<float> radii, centerPhi;
    ContactBuffer withCulling, without;
    const auto auditCulling = [&](std::size_t i) {
        const ContactDetectSettings& ds = scene.effects.colliders[i].settings.detect;
        if (!exact[i].sdf || ds.set == ContactSet::Vertex || !ds.culling) return;
        ContactDetectSettings off = ds;
        off.culling = false;
        ContactDetector culled(model, ds), full(model, off);
        const Sdf& sdf = sim.colliders[i]->sdf();
        culled.detect(model, sdf, local.x.data(), withCulling);
        full.detect(model, sdf, local.x.data(), without);
        const std::size_t ne = model.edges.size();
        const std::size_t nel = ne + (ds.set == ContactSet::VertexEdgeFace ? model.rest.triangles.size() : 0);
        centers.resize(nel);
        radii.resize(nel);
        centerPhi.resize(nel);
        for (std::size_t e = 0; e < nel; ++e) {
            const Vec3f* x = local.x.data();
            const BoundingSphere b = e < ne ? boundingSphere(x[model.edges[e][0]], x[model.edges[e][1]])
                                            : boundingSphere(x[model.rest.triangles[e - ne][0]], x[model.rest.triangles[e - ne][1]],
                                                             x[model.rest.triangles[e - ne][2]]);
            centers[e] = b.center;
            radii[e] = b.radius;
        }
        exact[i].sdf->wsSample(centers.data(), nel, centerPhi.data(), nullptr);
        const float shell = ds.thickness + ds.margin;
        for (std::size_t e = 0; e < nel; ++e) {
            const std::uint32_t* v = e < ne ? model.edges[e].data() : model.rest.triangles[e - ne].data();
            bool movable = false;
            for (int k = 0; k < (e < ne ? 2 : 3); ++k) movable = movable || model.invMass[v[k]] > 0.f;
            if (!movable || !(centerPhi[e] > radii[e] + shell)) continue;
            ++r.cullFar;
            r.cullFarCulled += culled.culled(e);
        }
        // Both buffers list contacts in item order (vertices, edges, faces): walked together,
        // a contact the culled one lacks, makes alone or answers differently counts (how many
        // after the first difference is only a measure of how wrong; the bound is 0).
        std::size_t a = 0;
        for (std::size_t b = 0; b < without.size(); ++b) {
            const auto key = [](const ContactBuffer& buf, std::size_t k) {
                return std::make_tuple(int(buf.kind[k]), buf.vertices[k][0], buf.vertices[k][1], buf.vertices[k][2]);
            };
            if (a < withCulling.size() && key(withCulling, a) == key(without, b)) {
                const bool same = withCulling.phi[a] == without.phi[b] && withCulling.point[a] == without.point[b] &&
                                  withCulling.normal[a] == without.normal[b] && withCulling.weights[a] == without.weights[b];
                r.cullMissed += !same;
                ++a;
            } else {
                ++r.cullMissed;
            }
        }
        r.cullMissed += withCulling.size() - a; // contacts that only the culled detection makes
        ++r.cullAudits;
    };
    // Penetration of every collider with an exact shape, and with `audit` its culling audit
    // on the same positions.
    const auto measurePen = [&](bool audit) {
        for (std::size_t i = 0; i < exact.size(); ++i) {
            if (!exact[i].sdf) continue;
            // Into the collider's own frame (its exact shape is there).
            const RigidTransform T = sim.colliders[i]->transformAt(sim.state.time);
            local.x.resize(nv);
            for (std::size_t v = 0; v < nv; ++v) local.x[v] = T.applyInverse(sim.state.x[v]);
            local.v = sim.state.v;
            local.xPrev = local.x;
            local.time = sim.state.time;
            const PenetrationStats p = measurePenetration(*exact[i].sdf, model, local, c.samplesPerEdge);
            penMax[i] = std::max(penMax[i], double(p.maxPenetration));
            if (audit) auditCulling(i);
        }
        r.penMeasured = true;
    };
    for (int k = 1; k <= r.frames; ++k) {
        const FrameMetrics& m = run.step();
        r.framesRun = k;
        if (m.nonFinite) {
            r.nonFinite = m.nonFinite;
            r.firstBadFrame = k;
            break;
        }
        const double e = m.kineticEnergy + m.potentialEnergy;
        eMax = std::max(eMax, e);
        // Strain and speed from the positions.
        std::size_t counted = 0;
        for (std::size_t ed = 0; ed < model.edges.size(); ++ed) {
            if (!(restLength[ed] > 0.f)) continue;
            const float st = length(sim.state.x[model.edges[ed][0]] - sim.state.x[model.edges[ed][1]]) / restLength[ed] - 1.f;
            strains[counted++] = st;
            r.strainMax = std::max(r.strainMax, double(st));
        }
        if (counted && sim.state.time >= strainFrom - 0.5 * dt) {
            const std::size_t q = std::min(counted - 1, std::size_t(std::ceil(0.99 * double(counted))) - 1);
            std::nth_element(strains.begin(), strains.begin() + std::ptrdiff_t(q), strains.begin() + std::ptrdiff_t(counted));
            r.strainP99 = std::max(r.strainP99, double(strains[q]));
        }
        double fastest = 0.0;
        for (std::size_t v = 0; v < nv; ++v) {
            fastest = std::max(fastest, double(length(sim.state.x[v] - xLast[v])) / dt);
            yLow = std::min(yLow, sim.state.x[v].y);
        }
        xLast = sim.state.x;
        r.maxSpeedMPerS = std::max(r.maxSpeedMPerS, fastest);
        if (c.settleS && sim.state.time >= *c.settleS * ts - 0.5 * dt)
            r.settleSpeedMPerS = std::max(r.settleSpeedMPerS.value_or(0.0), fastest);
        if (c.restS && !eStart && sim.state.time >= *c.restS * ts - 0.5 * dt) eStart = e;
        eEnd = e;
        if (jitter) jitter->observe(sim.state, k);
        if (sim.state.time >= penFrom - 0.5 * dt && (k % c.measureEvery == 0 || k == r.frames))
            measurePen(k % kCullAuditEvery == 0 || k == r.frames);
        if (c.thresholds.minYM && sim.state.time >= penFrom - 0.5 * dt) {
            std::size_t below = 0;
            for (const Vec3f& x : sim.state.x) below += x.y < *c.thresholds.minYM;
            r.through = std::max(r.through, below);
        }
        char stage[160];
        std::snprintf(stage, sizeof stage, "%s frame %d/%d", stagePrefix.c_str(), k, r.frames);
        if (!progress(stage, float(k) / float(r.frames))) {
            bar.finish();
            throw InterruptedError("in case " + c.name + " at frame " + std::to_string(k));
        }
    }
    r.wallS = seconds(t0);
    r.freeFallMPerS = gMag > 0.0 && yTop > yLow ? std::sqrt(2.0 * gMag * double(yTop - yLow)) : 0.0;
    // Against the start, or M g H where the start is near zero (a cloth starting at y = 0).
    const double eRef = std::max(std::fabs(e0), M * gMag * H);
    if (eRef > 0.0) r.energyGainPercent = 100.0 * (eMax - e0) / eRef;

    // Verdicts.
    if (r.nonFinite) r.failures.push_back(std::to_string(r.nonFinite) + " non-finite vertices at frame " + std::to_string(r.firstBadFrame));
    double worst = -1.0;
    for (std::size_t i = 0; i < exact.size(); ++i) {
        if (!exact[i].sdf) continue;
        const double bound = exact[i].thickness + c.thresholds.penetrationExtraVoxels * exact[i].voxel;
        const double ratio = penMax[i] / bound;
        if (ratio > worst) {
            worst = ratio;
            r.penM = penMax[i];
            r.boundM = bound;
            r.voxelM = exact[i].voxel;
            r.penCollider = i;
        }
        if (penMax[i] > bound)
            r.failures.push_back("penetration " + num(penMax[i] * 1e3) + " mm > bound " + num(bound * 1e3) +
                                 " mm (collider " + std::to_string(i) + ")");
    }
    if (r.cullMissed)
        r.failures.push_back("culling dropped, added or changed " + std::to_string(r.cullMissed) +
                             " contacts that detection without it finds (" + std::to_string(r.cullAudits) + " audits)");
    if (r.cullFar && double(r.cullFarCulled) < c.thresholds.culledFarShare * double(r.cullFar))
        r.failures.push_back("culling rejected " + num(100.0 * double(r.cullFarCulled) / double(r.cullFar)) + "% of " +
                             std::to_string(r.cullFar) + " far element checks (< " + num(100 * c.thresholds.culledFarShare) + "%)");
    if (r.through) r.failures.push_back(std::to_string(r.through) + " vertices below min_y_m " + num(*c.thresholds.minYM) + " m (through the solid)");
    if (shotKind(c.kind) && !r.nonFinite) {
        const Thresholds& t = c.thresholds;
        if (r.strainP99 > t.strainP99)
            r.failures.push_back("edge strain p99 " + num(100 * r.strainP99) + "% > " + num(100 * t.strainP99) + "%");
        if (r.strainMax > t.strainMax)
            r.failures.push_back("edge strain max " + num(100 * r.strainMax) + "% > " + num(100 * t.strainMax) + "%");
        if (!r.driven && r.energyGainPercent && *r.energyGainPercent > t.energyGainPercent)
            r.failures.push_back("energy rose " + num(*r.energyGainPercent) + "% above its start (> " + num(t.energyGainPercent) + "%)");
        if (r.settleSpeedMPerS && *r.settleSpeedMPerS > t.settleSpeedMPerS)
            r.failures.push_back("fastest vertex " + num(*r.settleSpeedMPerS * 1e3) + " mm/s after " + num(*c.settleS) +
                                 " s (> " + num(t.settleSpeedMPerS * 1e3) + " mm/s)");
    }
    if (c.restS && !r.nonFinite) {
        if (!eStart) r.failures.push_back("the rest window starts after the run ends");
        else if (M > 0.0 && gMag > 0.0 && H > 0.0) {
            r.driftPercent = 100.0 * (eEnd - *eStart) / (M * gMag * H);
            if (*r.driftPercent > c.thresholds.driftPercent)
                r.failures.push_back("energy drift +" + num(*r.driftPercent) + "% > " + num(c.thresholds.driftPercent) + "%");
        }
    }
    if (jitter && !r.nonFinite) {
        const double thick = scene.effects.colliders[c.jitterCollider].settings.detect.thickness;
        if (c.restS) {
            r.jitterM = pooledJitter(*jitter, *c.restS * ts, 1e18);
            r.jitterLag1 = pooledNormalMotionLag1(jitter->steps(), *c.restS * ts, 1e18);
            r.jitterBoundM = c.thresholds.jitterThicknessFraction * thick;
            if (!r.jitterM) r.failures.push_back("no contact vertices in the rest window");
            else if (*r.jitterM > *r.jitterBoundM)
                r.failures.push_back("resting jitter " + num(*r.jitterM * 1e3) + " mm > " + num(*r.jitterBoundM * 1e3) + " mm");
            // Chatter: contact vertices that reverse their normal motion frame after frame (a
            // cloth settling or creeping keeps its direction). Only where they move at all.
            if (shotKind(c.kind) && r.jitterM && *r.jitterM > 1e-5 && r.jitterLag1 && *r.jitterLag1 < c.thresholds.minLag1)
                r.failures.push_back("contact chatter: lag-1 correlation " + num(*r.jitterLag1, "%+.2f") + " < " +
                                     num(c.thresholds.minLag1, "%+.2f") + " at " + num(*r.jitterM * 1e3) + " mm/frame");
        }
        if (c.early) {
            const auto lag = [](const std::optional<double>& v) { return v ? num(*v, "%+.2f") : std::string("-"); };
            r.jitterEarlyM = pooledJitter(*jitter, c.early->first * ts, c.early->second * ts);
            r.jitterLateM = pooledJitter(*jitter, c.late->first * ts, c.late->second * ts);
            r.jitterEarlyLag1 = pooledNormalMotionLag1(jitter->steps(), c.early->first * ts, c.early->second * ts);
            r.jitterLateLag1 = pooledNormalMotionLag1(jitter->steps(), c.late->first * ts, c.late->second * ts);
            if (!r.jitterEarlyM || !r.jitterLateM) r.failures.push_back("no contact vertices in the early or late window");
            else if (*r.jitterLateM > *r.jitterEarlyM * c.thresholds.jitterGrowth)
                r.failures.push_back("jitter rose from " + num(*r.jitterEarlyM * 1e3) + " mm to " + num(*r.jitterLateM * 1e3) +
                                     " mm (> x" + num(c.thresholds.jitterGrowth) + "; lag-1 correlation early " +
                                     lag(r.jitterEarlyLag1) + ", late " + lag(r.jitterLateLag1) + ")");
        }
    }
    return r;
}

// ---- report -----------------------------------------------------------------------------------

std::string verdict(const Result& r)
{
    if (r.skipped) return "SKIP";
    if (r.c->expectFail) return r.passed() ? "PASS (expected FAIL: update cases.json)" : "FAIL (expected)";
    return r.passed() ? "PASS" : "FAIL";
}

std::string mdEscape(std::string s)
{
    for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
    return s;
}

std::string opt(const std::optional<double>& v, double scale, const char* f)
{
    return v ? num(*v * scale, f) : std::string("-");
}

std::string csv(const std::vector<Result>& rows)
{
    std::ostringstream o;
    o << "case,kind,what,verdict,expect,frames,frames_run,non_finite,penetration_m,penetration_voxels,bound_m,voxel_m,"
         "through,drift_percent,jitter_m,jitter_bound_m,jitter_early_m,jitter_late_m,jitter_lag1,jitter_early_lag1,"
         "jitter_late_lag1,strain_p99,strain_max,energy_gain_percent,driven,max_speed_m_per_s,free_fall_m_per_s,"
         "settle_speed_m_per_s,far_element_checks,far_culled_checks,culling_missed,wall_s,bake_s,failures\n";
    for (const Result& r : rows) {
        const Case& c = *r.c;
        std::string fails;
        for (const std::string& f : r.failures) fails += (fails.empty() ? "" : "; ") + f;
        if (r.skipped) fails = "skipped: " + r.skipWhy;
        o << c.name << ',' << c.kind << ',' << csvField(c.what) << ',' << csvField(verdict(r)) << ','
          << (c.expectFail ? "fail" : "pass") << ',' << r.frames << ',' << r.framesRun << ',' << r.nonFinite << ',';
        if (r.penMeasured) {
            o << num(r.penM, "%.6g") << ',' << (r.voxelM > 0 ? num(r.penM / r.voxelM, "%.4g") : "") << ','
              << num(r.boundM, "%.6g") << ',' << (r.voxelM > 0 ? num(r.voxelM, "%.6g") : "");
        } else {
            o << ",,,";
        }
        o << ',' << r.through << ',' << (r.driftPercent ? num(*r.driftPercent, "%.4g") : "") << ','
          << (r.jitterM ? num(*r.jitterM, "%.4g") : "") << ',' << (r.jitterBoundM ? num(*r.jitterBoundM, "%.4g") : "") << ','
          << (r.jitterEarlyM ? num(*r.jitterEarlyM, "%.4g") : "") << ',' << (r.jitterLateM ? num(*r.jitterLateM, "%.4g") : "")
          << ',' << (r.jitterLag1 ? num(*r.jitterLag1, "%.3f") : "") << ','
          << (r.jitterEarlyLag1 ? num(*r.jitterEarlyLag1, "%.3f") : "") << ','
          << (r.jitterLateLag1 ? num(*r.jitterLateLag1, "%.3f") : "") << ',' << num(r.strainP99, "%.4f") << ','
          << num(r.strainMax, "%.4f") << ',' << (r.energyGainPercent ? num(*r.energyGainPercent, "%.4g") : "") << ','
          << (r.driven ? "yes" : "no") << ',' << num(r.maxSpeedMPerS, "%.4g") << ',' << num(r.freeFallMPerS, "%.4g") << ','
          << (r.settleSpeedMPerS ? num(*r.settleSpeedMPerS, "%.4g") : "") << ',' << r.cullFar << ',' << r.cullFarCulled
          << ',' << r.cullMissed << ',' << num(r.wallS, "%.2f") << ',' << num(r.bakeS, "%.2f") << ',' << csvField(fails) << '\n';
    }
    return o.str();
}

/// "max mm (voxels) / bound mm", or n/a.
std::string penetrationCell(const Result& r)
{
    if (!r.penMeasured) return "n/a";
    std::string out = num(r.penM * 1e3, "%.2f");
    if (r.voxelM > 0) out += " (" + num(r.penM / r.voxelM, "%.2f") + ")";
    return out + " / " + num(r.boundM * 1e3, "%.2f");
}

/// "culled % of far / missed", or - where no audit ran (vertex contacts, culling off).
std::string cullingCell(const Result& r)
{
    if (!r.cullAudits) return "-";
    const std::string share = r.cullFar ? num(100.0 * double(r.cullFarCulled) / double(r.cullFar), "%.1f") : std::string("-");
    return share + " / " + std::to_string(r.cullMissed);
}

/// The "Notes:" list under a table: why each case failed, was skipped or is expected to fail.
std::string notesSection(const std::vector<Result>& rows)
{
    std::ostringstream o;
    bool notes = false;
    for (const Result& r : rows) {
        if (r.failures.empty() && !r.c->expectFail && !r.skipped) continue;
        if (!notes) o << "\nNotes:\n\n";
        notes = true;
        o << "- `" << r.c->name << "`: ";
        if (r.skipped) o << "skipped: " << r.skipWhy;
        for (std::size_t i = 0; i < r.failures.size(); ++i) o << (i ? "; " : "") << r.failures[i];
        if (r.c->expectFail) o << (r.failures.empty() ? "" : ". ") << "Expected to fail: " << r.c->reason;
        o << "\n";
    }
    return o.str();
}

/// The table of the shot kinds (drape, sweep): the physical bounds from the written state.
std::string shotMarkdown(const std::vector<Result>& rows, const std::string& casesFile)
{
    std::ostringstream o;
    o << "| case | what it tests | penetration mm (voxels) / bound | strain p99 / max % | energy gain % | fastest m/s (free fall) "
         "| settled mm/s | lag-1 | far culled % / missed | frames | wall s | result |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Result& r : rows) {
        const Case& c = *r.c;
        o << "| `" << c.name << "` | " << mdEscape(c.what) << " | ";
        if (r.skipped) {
            o << "- | - | - | - | - | - | - | - | - | SKIP |\n";
            continue;
        }
        o << penetrationCell(r);
        o << " | " << num(100 * r.strainP99, "%.1f") << " / " << num(100 * r.strainMax, "%.1f") << " | "
          << (r.energyGainPercent ? num(*r.energyGainPercent, "%+.2f") : std::string("-")) << (r.driven ? " (driven)" : "")
          << " | " << num(r.maxSpeedMPerS, "%.2f") << " (" << num(r.freeFallMPerS, "%.2f") << ") | "
          << (r.settleSpeedMPerS ? num(*r.settleSpeedMPerS * 1e3, "%.2g") : std::string("-")) << " | "
          << (r.jitterLag1 ? num(*r.jitterLag1, "%+.2f") : std::string("-")) << " | " << cullingCell(r) << " | " << r.framesRun
          << (r.framesRun < r.frames ? "/" + std::to_string(r.frames) : "") << " | " << num(r.wallS, "%.1f") << " | **"
          << verdict(r) << "** |\n";
    }
    o << notesSection(rows);
    o << "\nCases: `" << casesFile << "`. Penetration: depth below the exact surface (the mesh itself for baked "
         "colliders), sampled densely over the triangles; bound thickness + 0.5 voxel. strain: |x_a - x_b| / rest - 1 of "
         "every edge from the positions, p99 the largest per-frame 99th percentile (from windows.strain), max the "
         "largest single value (bounds 5% and 15% unless the case says). energy gain: how far kinetic (the solver's "
         "velocities) plus gravitational energy (from y = 0) rose above its start, % of the start (bound 1%; not "
         "asserted where colliders, pins or wind drive the cloth). fastest: from the positions, |dx| / frame time; "
         "free fall from the cloth's highest start point to its lowest point. settled: fastest vertex after "
         "windows.settle (bound 10 mm/s). lag-1: the contact vertices' normal motion over the rest window (bound >= "
         "-0.2 where it moves). far culled: on the frames where penetration is measured whose number is a multiple of "
         "5, fresh detectors (no holds carried from earlier detections) with and without culling on the same "
         "positions; of the elements whose centre lies farther from the exact surface than their bounding radius "
         "plus the shell, the share culled (bound >= 90% unless the case says), and missed: contacts found without "
         "culling that the culled detection lacks, adds or answers differently (bound 0).\n";
    return o.str();
}

std::string markdown(const std::vector<Result>& rows, const std::string& casesFile)
{
    if (!rows.empty() && shotKind(rows.front().c->kind)) return shotMarkdown(rows, casesFile);
    std::ostringstream o;
    o << "| case | what it tests | penetration mm (voxels) / bound mm | through | NaN | drift % | jitter mm/frame (bound) | far culled % / missed | frames | wall s | result |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Result& r : rows) {
        const Case& c = *r.c;
        o << "| `" << c.name << "` | " << mdEscape(c.what) << " | ";
        if (r.skipped) {
            o << "- | - | - | - | - | - | - | - | SKIP |\n";
            continue;
        }
        o << penetrationCell(r);
        o << " | " << (c.thresholds.minYM ? std::to_string(r.through) : std::string("-")) << " | " << r.nonFinite << " | "
          << (r.driftPercent ? num(*r.driftPercent, "%+.3f") : std::string("-")) << " | ";
        if (r.jitterM) o << num(*r.jitterM * 1e3, "%.3g") << " (" << num(*r.jitterBoundM * 1e3, "%.2g") << ")";
        if (r.jitterEarlyM && r.jitterLateM)
            o << (r.jitterM ? "; " : "") << "early " << num(*r.jitterEarlyM * 1e3, "%.3g") << ", late "
              << num(*r.jitterLateM * 1e3, "%.3g");
        if (!r.jitterM && !r.jitterEarlyM) o << "-";
        o << " | " << cullingCell(r) << " | " << r.framesRun << (r.framesRun < r.frames ? "/" + std::to_string(r.frames) : "") << " | "
          << num(r.wallS, "%.1f") << " | **" << verdict(r) << "** |\n";
    }
    o << notesSection(rows);
    o << "\nCases: `" << casesFile << "`. Penetration: depth below the exact surface, sampled densely over the "
         "triangles; bound thickness + 0.5 voxel. through: vertices below the case's min_y_m. drift: 100 (E_end - "
         "E_start) / (M |g| H) over the rest window. jitter: RMS normal motion of contact vertices per frame. far "
         "culled / missed: as for the shot table (share of far elements culled, bound >= 90% unless the case says; "
         "contacts culling dropped, added or changed, bound 0).\n";
    return o.str();
}

/// A --doc page and where its table goes: text[tableBegin, tableEnd) lies between the markers.
struct DocPage {
    std::string text;
    std::size_t tableBegin = 0, tableEnd = 0;
};

DocPage readDocPage(const std::string& path, const std::string& section)
{
    const std::string begin = "<!-- " + section + ": begin -->", end = "<!-- " + section + ": end -->";
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": --doc: cannot read the page");
    std::stringstream ss;
    ss << in.rdbuf();
    DocPage p;
    p.text = ss.str();
    const std::size_t b = p.text.find(begin), e = p.text.find(end);
    if (b == std::string::npos || e == std::string::npos || e < b)
        throw FormatError(path + ": --doc: the page has no '" + begin + "' ... '" + end + "' section");
    p.tableBegin = b + begin.size();
    p.tableEnd = e;
    return p;
}

} // namespace

int robustness(const RobustnessOptions& o, const std::function<void(const std::string&)>& checkOutput)
{
    const std::string file = o.cases.empty() ? std::string(SDFCLOTH_SOURCE_DIR) + "/tests/hard/cases.json" : o.cases;
    std::vector<Case> cases;
    std::vector<const Case*> selected;
    try {
        if (!(o.framesScale > 0.0) || !std::isfinite(o.framesScale))
            throw CaseFileError("--frames-scale: must be > 0");
        cases = loadCases(file);
        for (const std::string& name : o.only) {
            auto it = std::find_if(cases.begin(), cases.end(), [&](const Case& c) { return c.name == name; });
            if (it == cases.end()) throw CaseFileError(file + ": --case " + name + ": no such case");
            selected.push_back(&*it);
        }
        if (o.only.empty())
            for (const Case& c : cases) selected.push_back(&c);
        // Every scene parses before anything runs (a bake's grid stands in as a sphere).
        for (const Case* c : selected) {
            if (!fs::exists(c->scene)) throw CaseFileError(file + ": case " + c->name + ": scene " + c->scene + " not found");
            if (!c->bake) caseScene(*c, "");
        }
    } catch (const CaseFileError& e) {
        std::cerr << "sdfcloth: error: " << e.what() << "\n";
        return kExitUsage;
    }
    checkOutput(o.output);
    // --doc: the table between the markers of a Markdown page (docs/robustness.md), so the
    // page's figures come from this one command. Checked before the cases run, so a page
    // that cannot take the table does not cost the run; read again at the end, so edits made
    // to it meanwhile are kept.
    if (!o.doc.empty()) readDocPage(o.doc, o.docSection);
    std::error_code ec;
    fs::create_directory(o.output, ec);
    if (ec && !fs::is_directory(o.output)) throw IoError(o.output + ": cannot create the report folder: " + ec.message());

    ProgressBar bar("sdfcloth robustness", !o.quiet);
    const ProgressCallback progress = bar.callback();
    std::vector<Result> results;
    try {
        for (std::size_t i = 0; i < selected.size(); ++i) {
            const std::string prefix = "case " + std::to_string(i + 1) + "/" + std::to_string(selected.size()) + " " + selected[i]->name;
            results.push_back(runCase(*selected[i], o.framesScale, o.output, bar, progress, prefix));
        }
    } catch (const CaseFileError& e) {
        bar.finish();
        std::cerr << "sdfcloth: error: " << e.what() << "\n";
        return kExitUsage;
    }
    bar.finish();
    // The case file as the source tree names it (tests/hard/cases.json), else as given.
    std::string shown = file;
    {
        const fs::path rel = fs::absolute(file).lexically_normal().lexically_relative(fs::path(SDFCLOTH_SOURCE_DIR).lexically_normal());
        if (!rel.empty() && rel.begin()->string() != "..") shown = rel.string();
    }
    const std::string md = markdown(results, shown);
    writeFileAtomically((fs::path(o.output) / "robustness.csv").string(), csv(results));
    writeFileAtomically((fs::path(o.output) / "robustness.md").string(), md);
    if (!o.doc.empty()) {
        const DocPage page = readDocPage(o.doc, o.docSection);
        std::string body = "\nProduced by `" + o.commandLine + "`";
        if (o.threads > 0) body += " (" + std::to_string(o.threads) + " threads)";
        body += ".\n\n" + md + "\n";
        writeFileAtomically(o.doc, page.text.substr(0, page.tableBegin) + body + page.text.substr(page.tableEnd));
    }
    bool all = true, allSkipped = true;
    for (const Result& r : results) {
        all = all && r.asExpected();
        allSkipped = allSkipped && r.skipped;
    }
    if (!o.quiet) {
        std::printf("%s", md.c_str());
        std::printf("\nwrote %s/robustness.csv and robustness.md: %s\n", o.output.c_str(),
                    allSkipped ? "every case SKIPPED" : all ? "every case as expected" : "FAILURES");
    }
    if (allSkipped) return kSkipped;
    return all ? kExitOk : kExitBadInput;
}

} // namespace sdfcloth::cli
