// `sdfcloth simulate` as a user runs it: --explain, frames and metrics.csv (with its contact
// columns), determinism across thread counts, bad scenes that create nothing, exit codes, the
// contact-overflow warning; and sim/metrics.h itself.
#include "util/run_command.h"
#include "util/test_paths.h"

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::lines;
using test::runCommand;
using test::splitCsv;

namespace {

const std::string kExe = SDFCLOTH_EXE;

std::set<std::string> filesIn(const std::string& dir)
{
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

void writeFile(const std::string& path, const std::string& content)
{
    std::ofstream(path, std::ios::binary) << content;
}

/// metrics.csv as columns by name (every value as text).
std::map<std::string, std::vector<std::string>> csvColumns(const std::string& text)
{
    const std::vector<std::string> l = lines(text);
    std::map<std::string, std::vector<std::string>> cols;
    if (l.empty()) return cols;
    const std::vector<std::string> names = splitCsv(l[0]);
    for (std::size_t r = 1; r < l.size(); ++r) {
        const std::vector<std::string> cells = splitCsv(l[r]);
        EXPECT_EQ(cells.size(), names.size()) << "row " << r << ": " << l[r];
        for (std::size_t c = 0; c < names.size() && c < cells.size(); ++c) cols[names[c]].push_back(cells[c]);
    }
    return cols;
}

const char* const kMetricsHeader =
    "frame,time_s,step_seconds,kinetic_energy_j,potential_energy_j,max_speed_m_per_s,non_finite,first_bad_vertex,"
    "contacts,vertex_contacts,edge_contacts,face_contacts,culled,max_penetration_m,mean_penetration_m,"
    "contact_overflow";

/// An 11 x 11 cloth lying on the plane y = 0 at its 5 mm contact distance.
std::string restingScene(const std::string& colliderExtra)
{
    return R"({ "frames": 8,
        "cloth": { "rectangle": { "columns": 11, "rows": 11, "center": [0, 0.005, 0] } },
        "effects": { "gravity": {}, "stretch": {}, "bending": {},
                     "colliders": [ { "sdf": { "plane": {} })" + colliderExtra + R"( } ] } })";
}

} // namespace

TEST(SdfclothCli, ExplainListsExactlyTheScenesEffects)
{
    const auto r = runCommand({kExe, "simulate", test::shippedScene("hang.json"), "--explain"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // hang.json names gravity, stretch (with its default strain limit), shear, bending, damping
    // and one pin set (with the default tethers); the builder's fixed order puts the tethers
    // after the pins, the strain limit after the colliders, and damping last.
    const std::vector<std::string> expected = {"gravity:", "stretch:", "shear:",         "bending:",
                                               "pins:",    "tethers:", "strain limit:", "damping:"};
    std::vector<std::string> effects;
    for (const std::string& l : lines(r.out)) {
        const std::size_t dot = l.find(". ");
        if (l.rfind("  ", 0) == 0 && dot != std::string::npos && dot < 6) {
            effects.push_back(l.substr(dot + 2, l.find(':') - dot - 1));
        }
    }
    EXPECT_EQ(effects, expected) << r.out;
    EXPECT_NE(r.out.find("441 vertices"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("pins: 2 vertices"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("collider"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("wind"), std::string::npos) << r.out;
}

TEST(SdfclothCli, ShortRunWritesFramesAndMetrics)
{
    const std::string dir = test::scratchDir("cloth_cli_run");
    const std::string out = dir + "/out";
    const auto r = runCommand({kExe, "simulate", test::shippedScene("drape-sphere.json"), "-o", out, "--frames", "5"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err; // not a terminal: no progress bar
    // drape-sphere.json has output.every = 2: the rest frame, frames 2 and 4, and the last (5).
    EXPECT_EQ(filesIn(out), (std::set<std::string>{"checkpoint.bin", "frame.0000.obj", "frame.0002.obj",
                                                   "frame.0004.obj", "frame.0005.obj", "jitter.csv", "metrics.csv"}));
    // metrics.csv: the header and one row per simulated frame, frame 0 included.
    const std::vector<std::string> csv = lines(test::readFile(out + "/metrics.csv"));
    ASSERT_EQ(csv.size(), 7u) << test::readFile(out + "/metrics.csv");
    EXPECT_EQ(csv[0], kMetricsHeader);
    EXPECT_EQ(csv[0], MetricsCsvWriter::header());
    for (int k = 0; k <= 5; ++k) EXPECT_EQ(csv[k + 1].rfind(std::to_string(k) + ",", 0), 0u) << csv[k + 1];
    for (const char* needle : {"frames", "5 simulated", "4 written", "ms/frame", "wall", out.c_str()}) {
        EXPECT_NE(r.out.find(needle), std::string::npos) << needle << "\n" << r.out;
    }
    // The frames are meshes: 41 x 41 vertices, the rest frame at y = 1, later ones falling.
    const TriMesh f0 = loadMesh(out + "/frame.0000.obj");
    const TriMesh f4 = loadMesh(out + "/frame.0004.obj");
    ASSERT_EQ(f0.positions.size(), 41u * 41u);
    EXPECT_EQ(f0.triangles.size(), 2u * 40u * 40u);
    EXPECT_FLOAT_EQ(f0.bounds().max.y, 1.f);
    EXPECT_LT(f4.bounds().max.y, 1.f);

    // A folder holding that run is refused (the new run's frames would sit beside the old
    // run's later ones), naming what it holds and the flags; nothing in it changes.
    writeFile(out + "/notes.txt", "the user's own file");
    const std::set<std::string> before = filesIn(out);
    const std::vector<std::string> again = {kExe, "simulate", test::shippedScene("drape-sphere.json"), "-o", out, "--frames", "2",
                                            "--format", "ply", "--quiet"};
    const auto refused = runCommand(again);
    EXPECT_EQ(refused.exitCode, 1) << refused.err;
    for (const char* needle : {"holds an earlier run", "metrics.csv", "4 frame files", "--overwrite", "--resume"})
        EXPECT_NE(refused.err.find(needle), std::string::npos) << needle << "\n" << refused.err;
    EXPECT_EQ(filesIn(out), before);
    // --overwrite replaces that run's files, and only those; --format ply overrides the scene.
    std::vector<std::string> overwrite = again;
    overwrite.push_back("--overwrite");
    const auto p = runCommand(overwrite);
    ASSERT_EQ(p.exitCode, 0) << p.err;
    EXPECT_TRUE(p.out.empty()) << p.out;
    EXPECT_EQ(filesIn(out), (std::set<std::string>{"checkpoint.bin", "frame.0000.ply", "frame.0002.ply", "jitter.csv",
                                                   "metrics.csv", "notes.txt"}));
    EXPECT_EQ(test::readFile(out + "/notes.txt"), "the user's own file");
    EXPECT_EQ(loadMesh(out + "/frame.0002.ply").positions.size(), 41u * 41u);
    EXPECT_EQ(lines(test::readFile(out + "/metrics.csv")).size(), 4u);
    // With a bad scene --overwrite loses nothing: the old run goes only once the new one loads.
    const std::string bad = dir + "/bad.json";
    writeFile(bad, R"({"cloth": {"rectangle": {"rows": 1}}})");
    EXPECT_EQ(runCommand({kExe, "simulate", bad, "-o", out, "--overwrite", "--quiet"}).exitCode, 1);
    EXPECT_TRUE(fs::exists(out + "/frame.0002.ply"));
    // --overwrite and --resume together are bad usage.
    EXPECT_EQ(runCommand({kExe, "simulate", "--resume", out, "--overwrite"}).exitCode, 2);
}

TEST(SdfclothCli, FramesAreIdenticalForAnyThreadCount)
{
    const std::string dir = test::scratchDir("cloth_cli_threads");
    std::vector<std::string> outs;
    for (const char* threads : {"1", "2", "8"}) {
        const std::string out = dir + "/t" + threads;
        const auto r = runCommand(
            {kExe, "simulate", test::shippedScene("drape-sphere.json"), "-o", out, "--frames", "6", "--threads", threads, "-q"});
        ASSERT_EQ(r.exitCode, 0) << threads << ": " << r.err;
        outs.push_back(out);
    }
    const std::set<std::string> names = filesIn(outs[0]);
    // frames 0, 2, 4, 6 + metrics.csv + jitter.csv (its metrics.jitter block) + checkpoint.bin
    EXPECT_EQ(names.size(), 7u);
    for (const std::string& name : names) {
        if (name == "metrics.csv" || name == "checkpoint.bin") continue; // have wall-clock times
        const std::string ref = test::readFile(outs[0] + "/" + name);
        for (std::size_t i = 1; i < outs.size(); ++i) {
            EXPECT_TRUE(test::readFile(outs[i] + "/" + name) == ref) << name << " differs in " << outs[i];
        }
    }
    EXPECT_EQ(filesIn(outs[1]), names);
    EXPECT_EQ(filesIn(outs[2]), names);
}

TEST(SdfclothCli, BadScenesExitOneAndCreateNothing)
{
    const std::string dir = test::scratchDir("cloth_cli_bad");
    const std::string good = test::readFile(test::shippedScene("hang.json"));
    struct Case {
        const char* name;
        std::string text;
        const char* needle; // in stderr
    };
    const std::vector<Case> cases = {
        {"syntax.json", "{ \"version\": 1, \"frames\": }", "syntax.json"},
        {"unknown-key.json", R"({"version": 1, "cloth": {"rectangle": {}}, "framez": 3})", "framez"},
        {"negative-thickness.json", R"({"cloth": {"rectangle": {}}, "material": {"thickness": -0.1}})",
         "material.thickness"},
        {"collider-thickness.json",
         R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [{"sdf": {"plane": {}}}, {"sdf": {"plane": {}}, "thickness": -1}]}})",
         "effects.colliders[1].thickness"},
    };
    ASSERT_FALSE(good.empty());
    for (const Case& c : cases) {
        const std::string path = dir + "/" + c.name;
        writeFile(path, c.text);
        const std::string out = dir + "/out-" + c.name;
        const auto r = runCommand({kExe, "simulate", path, "-o", out});
        EXPECT_EQ(r.exitCode, 1) << c.name << ": " << r.out << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find("sdfcloth: error: "), std::string::npos) << c.name << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.name;
    }
    // A missing scene, and an output folder whose parent is missing.
    const auto missing = runCommand({kExe, "simulate", dir + "/nope.json", "-o", dir + "/out-missing"});
    EXPECT_EQ(missing.exitCode, 1) << missing.err;
    EXPECT_NE(missing.err.find("nope.json"), std::string::npos) << missing.err;
    EXPECT_FALSE(fs::exists(dir + "/out-missing"));
    const auto noParent = runCommand({kExe, "simulate", test::shippedScene("hang.json"), "-o", dir + "/a/b/out"});
    EXPECT_EQ(noParent.exitCode, 1) << noParent.err;
    EXPECT_NE(noParent.err.find("does not exist"), std::string::npos) << noParent.err;
    EXPECT_FALSE(fs::exists(dir + "/a"));
}

TEST(SdfclothCli, UsageErrorsExitTwo)
{
    const std::string dir = test::scratchDir("cloth_cli_usage");
    const std::string out = dir + "/out";
    const std::vector<std::vector<std::string>> bad = {
        {kExe},                                                            // no subcommand
        {kExe, "frobnicate"},                                              // unknown subcommand
        {kExe, "simulate"},                                                // no scene
        {kExe, "simulate", test::shippedScene("hang.json")},                            // no -o
        {kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--frames", "0"}, // not positive
        {kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--frames", "x"},
        {kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--format", "stl"},
        {kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--threads", "-1"},
        {kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--bogus"},
    };
    for (const auto& argv : bad) {
        const auto r = runCommand(argv);
        std::string cmd;
        for (const auto& a : argv) cmd += a + " ";
        EXPECT_EQ(r.exitCode, 2) << cmd << "\n" << r.err;
        EXPECT_FALSE(r.err.empty()) << cmd;
    }
    EXPECT_FALSE(fs::exists(out));
    for (const char* flag : {"--help", "--version"}) {
        EXPECT_EQ(runCommand({kExe, flag}).exitCode, 0) << flag;
    }
    const auto help = runCommand({kExe, "simulate", "--help"});
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.out.find("--explain"), std::string::npos) << help.out;
}

TEST(SdfclothCli, NonFiniteFrameStopsBeforeWritingIt)
{
    // A kinematic pin thrown to 3e38 m: the stretch constraints next to it overflow at frame 1.
    const std::string dir = test::scratchDir("cloth_cli_nan");
    const std::string path = dir + "/blowup.json";
    writeFile(path, R"({"frames": 10, "cloth": {"rectangle": {"columns": 5, "rows": 5}},
      "effects": {"stretch": {}, "kinematic_pins": [{"vertices": [0],
        "keys": [{"time": 0}, {"time": 0.02, "translate": [3e38, 3e38, 0]}]}]}})");
    const std::string out = dir + "/out";
    const auto r = runCommand({kExe, "simulate", path, "-o", out});
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    EXPECT_NE(r.err.find(path + ": frame 1: vertex 0 is not finite (NaN or inf); stopping before writing it"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(filesIn(out), (std::set<std::string>{"checkpoint.bin", "frame.0000.obj", "metrics.csv"}));
    // metrics.csv keeps the bad frame's row: how many vertices, and the first.
    const std::vector<std::string> csv = lines(test::readFile(out + "/metrics.csv"));
    ASSERT_EQ(csv.size(), 3u);
    EXPECT_EQ(csv[2].rfind("1,", 0), 0u) << csv[2];
    const auto cols = csvColumns(test::readFile(out + "/metrics.csv"));
    ASSERT_EQ(cols.at("first_bad_vertex").size(), 2u);
    EXPECT_EQ(cols.at("first_bad_vertex")[0], "");
    EXPECT_EQ(cols.at("first_bad_vertex")[1], "0");
    EXPECT_NE(cols.at("non_finite")[1], "0");
    EXPECT_EQ(cols.at("contacts")[1], "0"); // no collider
}

TEST(SdfclothCli, MetricsCountContactsOfAClothOnAPlane)
{
    const std::string dir = test::scratchDir("cloth_cli_contacts");
    writeFile(dir + "/rest.json", restingScene(""));
    const auto r = runCommand({kExe, "simulate", dir + "/rest.json", "-o", dir + "/out"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err; // no overflow: no warning
    EXPECT_NE(r.out.find("contacts  1 collider; last frame"), std::string::npos) << r.out;
    const auto cols = csvColumns(test::readFile(dir + "/out/metrics.csv"));
    ASSERT_EQ(cols.at("frame").size(), 9u); // frames 0..8
    // Frame 0 is the rest state, before any detection.
    EXPECT_EQ(cols.at("contacts")[0], "0");
    for (std::size_t k = 1; k < 9; ++k) {
        SCOPED_TRACE(k);
        const long contacts = std::stol(cols.at("contacts")[k]);
        EXPECT_GT(contacts, 0);
        EXPECT_EQ(contacts, std::stol(cols.at("vertex_contacts")[k]) + std::stol(cols.at("edge_contacts")[k]) +
                                std::stol(cols.at("face_contacts")[k]));
        const double maxPen = std::stod(cols.at("max_penetration_m")[k]);
        const double meanPen = std::stod(cols.at("mean_penetration_m")[k]);
        EXPECT_GE(maxPen, meanPen);
        EXPECT_GE(meanPen, 0.0);
        EXPECT_LT(maxPen, 0.01);
        EXPECT_EQ(cols.at("contact_overflow")[k], "0");
        EXPECT_GE(std::stol(cols.at("culled")[k]), 0);
    }

    // hang.json has no collider: every contact column is 0 in every row.
    const auto h = runCommand({kExe, "simulate", test::shippedScene("hang.json"), "-o", dir + "/hang", "--frames", "3", "-q"});
    ASSERT_EQ(h.exitCode, 0) << h.err;
    const auto hc = csvColumns(test::readFile(dir + "/hang/metrics.csv"));
    for (const char* name : {"contacts", "vertex_contacts", "edge_contacts", "face_contacts", "culled",
                             "max_penetration_m", "mean_penetration_m", "contact_overflow"}) {
        ASSERT_EQ(hc.at(name).size(), 4u) << name;
        for (const std::string& v : hc.at(name)) EXPECT_EQ(v, "0") << name;
    }
}

TEST(SdfclothCli, ContactOverflowWarnsOnceNamingTheCollider)
{
    const std::string dir = test::scratchDir("cloth_cli_overflow");
    writeFile(dir + "/capped.json", restingScene(R"(, "max_contacts": 5)"));
    for (const bool quiet : {false, true}) {
        SCOPED_TRACE(quiet);
        std::vector<std::string> argv = {kExe, "simulate", dir + "/capped.json", "-o", dir + "/out", "--overwrite"};
        if (quiet) argv.push_back("-q");
        const auto r = runCommand(argv);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_NE(r.err.find("sdfcloth: warning: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("effects.colliders[0] ('plane', max_contacts 5)"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("max_contacts"), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find("warning"), r.err.rfind("warning")) << "warned more than once: " << r.err;
        const auto cols = csvColumns(test::readFile(dir + "/out/metrics.csv"));
        EXPECT_LE(std::stol(cols.at("contacts").back()), 5);
        EXPECT_GT(std::stol(cols.at("contact_overflow").back()), 0);
        // The overflow column is a running total.
        for (std::size_t k = 1; k < cols.at("contact_overflow").size(); ++k) {
            EXPECT_GE(std::stol(cols.at("contact_overflow")[k]), std::stol(cols.at("contact_overflow")[k - 1]));
        }
    }
}

// ---- sim/metrics.h ----------------------------------------------------------------------

TEST(SimMetrics, EnergiesSpeedAndNonFiniteVertices)
{
    RectangleSettings s;
    s.columns = s.rows = 3;
    s.center = {0.f, 2.f, 0.f};
    const ClothModel model = makeRectangleModel(s, 0.5f); // 1 m^2 at 0.5 kg/m^2
    ClothState state = makeRestState(model);
    state.time = 0.25;
    double mass = 0.0;
    for (float m : model.mass) mass += m;
    ASSERT_NEAR(mass, 0.5, 1e-6);

    FrameMetrics m = measureFrame(model, state, {0.f, -10.f, 0.f});
    EXPECT_EQ(m.time, 0.25);
    EXPECT_EQ(m.kineticEnergy, 0.0);
    EXPECT_NEAR(m.potentialEnergy, 0.5 * 10.0 * 2.0, 1e-5); // m g h
    EXPECT_EQ(m.maxSpeed, 0.f);
    EXPECT_EQ(m.nonFinite, 0u);
    EXPECT_EQ(m.firstBadVertex, kNoBadVertex);
    EXPECT_EQ(measureFrame(model, state, {}).potentialEnergy, 0.0); // no gravity

    for (Vec3f& v : state.v) v = {3.f, 0.f, 4.f};
    state.v[4] = {0.f, 10.f, 0.f};
    m = measureFrame(model, state, {0.f, -10.f, 0.f});
    const double expectedKe = 0.5 * (mass - model.mass[4]) * 25.0 + 0.5 * model.mass[4] * 100.0;
    EXPECT_NEAR(m.kineticEnergy, expectedKe, 1e-6);
    EXPECT_FLOAT_EQ(m.maxSpeed, 10.f);

    state.x[7].z = std::nanf("");
    state.v[5].x = INFINITY;
    m = measureFrame(model, state, {0.f, -10.f, 0.f});
    EXPECT_EQ(m.nonFinite, 2u);
    EXPECT_EQ(m.firstBadVertex, 5u);
    EXPECT_TRUE(std::isfinite(m.kineticEnergy) && std::isfinite(m.potentialEnergy));

    state.x.pop_back();
    EXPECT_THROW(measureFrame(model, state, {}), ValueError);
}

TEST(SimMetrics, CsvIsCompleteAtEveryCheckpoint)
{
    const std::string dir = test::scratchDir("metrics_csv");
    const std::string path = dir + "/metrics.csv";
    MetricsCsvWriter csv(path, 3);
    FrameMetrics m;
    for (int k = 0; k < 5; ++k) {
        m.frame = k;
        m.time = 0.01 * k;
        csv.add(m);
        if (k < 2) EXPECT_FALSE(fs::exists(path)) << k; // before the first checkpoint
    }
    // Checkpoint after 3 rows: header + rows 0..2, whole lines only.
    std::vector<std::string> l = lines(test::readFile(path));
    ASSERT_EQ(l.size(), 4u);
    EXPECT_EQ(l[0], MetricsCsvWriter::header());
    EXPECT_EQ(l[3], "2,0.02,0,0,0,0,0,,0,0,0,0,0,0,0,0");
    EXPECT_EQ(test::readFile(path).back(), '\n');
    m.frame = 5;
    m.nonFinite = 3;
    m.firstBadVertex = 17;
    csv.add(m);
    EXPECT_EQ(lines(test::readFile(path)).size(), 7u); // second checkpoint at 6 rows
    csv.flush();
    l = lines(test::readFile(path));
    ASSERT_EQ(l.size(), 7u);
    EXPECT_EQ(l[6], "5,0.04,0,0,0,0,3,17,0,0,0,0,0,0,0,0");
    EXPECT_EQ(csv.rows(), 6u);
    EXPECT_EQ(filesIn(dir).size(), 1u); // no temp files
    EXPECT_EQ(test::readFile(path), csv.text());
}

namespace {

/// A collider whose stats() are whatever the test says (for addContactMetrics).
class FakeCollider final : public ColliderEffect {
public:
    explicit FakeCollider(ColliderStats s) : mStats(s) {}
    std::string name() const override { return "collider"; }
    std::string describe() const override { return "fake"; }
    unsigned phases() const override { return 0; }
    const Sdf& sdf() const override { return mSdf; }
    const ColliderSettings& settings() const override { return mSettings; }
    RigidTransform transformAt(double) const override { return {}; }
    void appendMotionKey(const RigidKey&) override {}
    void setSdf(SdfPtr) override {}
    ColliderStats stats() const override { return mStats; }

private:
    PlaneSdf mSdf{{0.f, 1.f, 0.f}, 0.f};
    ColliderSettings mSettings;
    ColliderStats mStats;
};

} // namespace

TEST(SimMetrics, ContactColumnsSumOverColliders)
{
    ColliderStats a;
    a.detect.vertexContacts = 3;
    a.detect.edgeContacts = 1;
    a.detect.faceContacts = 0;
    a.detect.edgesCulled = 10;
    a.detect.facesCulled = 20;
    a.maxPenetration = 0.002f;
    a.meanPenetration = 0.001f;
    a.overflow = 2;
    a.overflowTotal = 7;
    ColliderStats b;
    b.detect.faceContacts = 4;
    b.detect.edgesCulled = 1;
    b.maxPenetration = 0.004f;
    b.meanPenetration = 0.003f;
    b.overflowTotal = 1;
    ColliderStats idle; // nothing touching: must not pull the mean down
    idle.detect.facesCulled = 100;
    const FakeCollider ca(a), cb(b), cIdle(idle);

    FrameMetrics m;
    m.frame = 4;
    m.kineticEnergy = 1.5;
    addContactMetrics(m, {&ca, &cIdle, &cb});
    EXPECT_EQ(m.contacts, 8u);
    EXPECT_EQ(m.vertexContacts, 3u);
    EXPECT_EQ(m.edgeContacts, 1u);
    EXPECT_EQ(m.faceContacts, 4u);
    EXPECT_EQ(m.culled, 131u);
    EXPECT_FLOAT_EQ(m.maxPenetration, 0.004f);
    EXPECT_NEAR(m.meanPenetration, (4 * 0.001 + 4 * 0.003) / 8.0, 1e-9); // contact-weighted
    EXPECT_EQ(m.contactOverflow, 8u);                                     // run totals
    EXPECT_EQ(m.frame, 4);                                                // the rest untouched
    EXPECT_EQ(m.kineticEnergy, 1.5);

    // No colliders (or only idle ones): zeros, also over stale values.
    addContactMetrics(m, {});
    EXPECT_EQ(m.contacts + m.vertexContacts + m.edgeContacts + m.faceContacts + m.culled + m.contactOverflow, 0u);
    EXPECT_EQ(m.maxPenetration, 0.f);
    EXPECT_EQ(m.meanPenetration, 0.f);
    addContactMetrics(m, {&cIdle});
    EXPECT_EQ(m.contacts, 0u);
    EXPECT_EQ(m.culled, 100u);
    EXPECT_EQ(m.meanPenetration, 0.f);

    // The row carries them, in the header's order.
    addContactMetrics(m, {&ca, &cb});
    const std::string dir = test::scratchDir("metrics_contacts");
    MetricsCsvWriter csv(dir + "/metrics.csv", 0);
    csv.add(m);
    const std::vector<std::string> l = lines(csv.text());
    ASSERT_EQ(l.size(), 2u);
    EXPECT_EQ(l[0], kMetricsHeader);
    const auto cols = csvColumns(csv.text());
    EXPECT_EQ(cols.at("contacts")[0], "8");
    EXPECT_EQ(cols.at("vertex_contacts")[0], "3");
    EXPECT_EQ(cols.at("edge_contacts")[0], "1");
    EXPECT_EQ(cols.at("face_contacts")[0], "4");
    EXPECT_EQ(cols.at("culled")[0], "31");
    EXPECT_NEAR(std::stod(cols.at("max_penetration_m")[0]), 0.004, 1e-9);
    EXPECT_NEAR(std::stod(cols.at("mean_penetration_m")[0]), 0.002, 1e-9);
    EXPECT_EQ(cols.at("contact_overflow")[0], "8");
}

// ---- sdfcloth robustness: bad case files ----------------------------------------------------

TEST(SdfclothRobustness, ABadCaseFileIsRefusedNamingTheKeyAndWritesNothing)
{
    // The case reader is the scene parser's (scene/json_reader.h): the same messages, duplicate
    // keys refused, exit 2 before any case runs or anything is written.
    const std::string dir = test::scratchDir("RobustnessBadCases");
    const std::string scene = test::shippedScene("hang.json");
    const std::string head = R"({"cases": [{"name": "a", "what": "x", "scene": ")" + scene + R"(", "kind": "drape")";
    const std::vector<std::pair<std::string, std::string>> bad = {
        {"{\"cases\": [], \"extra\": 1}", "extra: unknown key (allowed here: version, description, cases)"},
        {R"({"version": 2, "cases": []})", "version: must be 1"},
        {R"({"cases": []})", "cases: must not be empty"},
        {R"({"description": "no cases"})", "cases: missing required key"},
        {R"({"cases": [{"name": "a", "name": "b"}]})", "cases[0].name: duplicate key"},
        {head + R"(, "windows": {"strain": "0.5"}}]})", "cases[0].windows.strain: must be a number, got a string"},
        {head + R"(, "measure": {"every": 0}}]})", "cases[0].measure.every: must be in [1, 1000000], got 0"},
        {head + R"(, "kind": "drop"}]})", "cases[0].kind: duplicate key"},
        {head + R"(, "thresholds": {"strain_max": 0.3}}]})",
         "cases[0].thresholds.strain_max: overrides a default without a reason (threshold_reasons.strain_max)"},
        {head + "}, " + head.substr(11) + "}]}", "cases[1].name: 'a' is used twice"},
        {head + R"(, "expect": "fail"}]})", "cases[0].reason: an expected failure needs a reason"},
        {"{\"cases\": [1, 2", "parse error at line 1, column 16: syntax error"}, // not JSON
    };
    for (const auto& [json, message] : bad) {
        SCOPED_TRACE(json);
        writeFile(dir + "/c.json", json);
        const std::string out = dir + "/out";
        const auto r = runCommand({kExe, "robustness", dir + "/c.json", "-o", out, "--quiet"});
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_NE(r.err.find("c.json: " + message), std::string::npos) << r.err;
        EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
        EXPECT_FALSE(fs::exists(out)) << "wrote " << out;
    }
}

TEST(SdfclothCli, AWedgeRunFromItsManifestGivesTheFramesOfItsScenesRunByHand)
{
    // Three frictions of a cloth dropped onto a sphere: `sdfcloth wedge` writes the scenes and
    // the manifest, `xargs -P 2` runs it from another folder; the same three scenes written and
    // run by hand give the same frames, byte for byte. The scene's mesh is found from the
    // wedge folder.
    const std::string dir = test::scratchDir("cloth_cli_wedge");
    std::string obj;
    for (int r = 0; r < 9; ++r)
        for (int c = 0; c < 9; ++c) obj += "v " + std::to_string(0.1 * c) + " 0.5 " + std::to_string(0.1 * r) + "\n";
    for (int r = 0; r < 8; ++r)
        for (int c = 0; c < 8; ++c) {
            const int a = r * 9 + c + 1, b = a + 1, d = a + 9, e = d + 1;
            obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(e) + "\nf " +
                   std::to_string(a) + " " + std::to_string(e) + " " + std::to_string(d) + "\n";
        }
    writeFile(dir + "/cloth.obj", obj);
    const std::string scene = R"({"version": 1, "frames": 20, "cloth": {"mesh": {"path": "cloth.obj"}},
        "material": {"friction": FRICTION}, "output": {"every": 10},
        "effects": {"gravity": {}, "stretch": {}, "colliders": [{"sdf": {"sphere": {"center": [0.3, 0.24, 0.3], "radius": 0.25}}}]}})";
    const auto withFriction = [&](const std::string& f) {
        std::string s = scene;
        s.replace(s.find("FRICTION"), 8, f);
        return s;
    };
    writeFile(dir + "/scene.json", withFriction("0.3"));
    const std::vector<std::string> values{"0", "0.4", "0.9"};
    // (A folder name with a space and a quote: the manifest's lines are shell-quoted.)
    const std::string wd = dir + "/w it's";
    const auto w = runCommand({kExe, "wedge", dir + "/scene.json", "--vary", "material.friction=0, 0.4,0.9", "-o",
                               wd, "--command", kExe, "--simulate-flags", "-q --threads 1"});
    ASSERT_EQ(w.exitCode, 0) << w.err;
    const std::string manifest = wd + "/manifest.txt";
    ASSERT_EQ(test::lines(test::readFile(manifest)).size(), 3u);
    const auto x = runCommand({"/bin/sh", "-c", "cd / && xargs -d '\\n' -P 2 -I{} sh -c '{}' < \"" + manifest + "\""});
    ASSERT_EQ(x.exitCode, 0) << x.err;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const std::string hand = dir + "/hand" + std::to_string(i);
        writeFile(hand + ".json", withFriction(values[i]));
        const auto r = runCommand({kExe, "simulate", hand + ".json", "-o", hand, "-q", "--threads", "1"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string wedge = wd + "/wedge.000" + std::to_string(i);
        const std::set<std::string> names = filesIn(hand);
        EXPECT_EQ(filesIn(wedge), names);
        EXPECT_TRUE(names.count("frame.0020.obj"));
        for (const std::string& name : names) {
            if (name == "metrics.csv" || name == "checkpoint.bin") continue; // wall-clock times
            EXPECT_TRUE(test::readFile(wedge + "/" + name) == test::readFile(hand + "/" + name)) << name << ", wedge " << i;
        }
        EXPECT_EQ(test::withoutStepSeconds(test::readFile(wedge + "/metrics.csv")),
                  test::withoutStepSeconds(test::readFile(hand + "/metrics.csv")));
    }
    // The frictions differ where the cloth slides off the sphere: three different runs.
    EXPECT_FALSE(test::readFile(dir + "/hand0/frame.0020.obj") == test::readFile(dir + "/hand2/frame.0020.obj"));
    // Again into the same folder: refused (exit 1) unless --overwrite; a bad --vary is usage (2).
    EXPECT_EQ(runCommand({kExe, "wedge", dir + "/scene.json", "--vary", "material.friction=0", "-o", wd, "-q"}).exitCode, 1);
    EXPECT_EQ(runCommand({kExe, "wedge", dir + "/scene.json", "--vary", "material.friction=0", "-o", wd, "-q",
                          "--overwrite"}).exitCode, 0);
    EXPECT_EQ(test::lines(test::readFile(manifest)).size(), 1u);
    EXPECT_EQ(runCommand({kExe, "wedge", dir + "/scene.json", "--vary", "material.friction", "-o", dir + "/w2"}).exitCode, 2);
}

// ---- inputs that parse but mean something wrong: exit 1, a message naming file and key, no output

namespace {

/// A 5^3-voxel ball's values (negative at the centre) as a level set named "surface".
openvdb::FloatGrid::Ptr ballGrid(float background, float inside, float outside, double voxel = 0.01)
{
    initializeOpenVdb();
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(background);
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    g->setName("surface");
    g->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    for (int i = -2; i <= 2; ++i)
        for (int j = -2; j <= 2; ++j)
            for (int k = -2; k <= 2; ++k)
                g->tree().setValue(openvdb::Coord(i, j, k), i == 0 && j == 0 && k == 0 ? inside : outside);
    return g;
}

/// `sdfcloth simulate` of a scene whose collider is `grid`, written as <name>.vdb: exit 1, the
/// message naming the scene, the key and the file and saying `says`; no output folder.
void expectRefusedCollider(const std::string& name, const openvdb::GridBase::Ptr& grid, const std::string& says)
{
    const std::string dir = test::scratchDir("cloth_cli_meaning_" + name);
    writeVdb(dir + "/" + name + ".vdb", {grid});
    const std::string scene = dir + "/scene.json";
    writeFile(scene, R"({"cloth": {"rectangle": {"columns": 3, "rows": 3}},
        "effects": {"gravity": {}, "colliders": [{"sdf": {"vdb": ")" + name + R"(.vdb"}}]}})");
    const auto r = runCommand({kExe, "simulate", scene, "-o", dir + "/out", "-q"});
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    for (const std::string& needle : {scene + ": effects.colliders[0].sdf.vdb", name + ".vdb", says})
        EXPECT_NE(r.err.find(needle), std::string::npos) << needle << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out"));
}

} // namespace

TEST(SdfclothCliMeaning, InvertedLevelSetSign) { expectRefusedCollider("inverted", ballGrid(-0.03f, 0.01f, -0.01f), "sign is inverted"); }

TEST(SdfclothCliMeaning, UnsignedDistanceField) { expectRefusedCollider("unsigned", ballGrid(0.03f, 0.f, 0.01f), "unsigned distance field"); }

TEST(SdfclothCliMeaning, EmptyGrid)
{
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.03f);
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    g->setName("surface");
    expectRefusedCollider("empty", g, "no active voxels");
}

TEST(SdfclothCliMeaning, GridThatIsNotALevelSet)
{
    openvdb::FloatGrid::Ptr g = ballGrid(0.03f, -0.01f, 0.01f);
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    expectRefusedCollider("fog", g, "not a level set");
}

TEST(SdfclothCliMeaning, NonCubicVoxels)
{
    openvdb::FloatGrid::Ptr g = ballGrid(0.03f, -0.01f, 0.01f);
    auto xf = openvdb::math::Transform::createLinearTransform(0.01);
    xf->postScale(openvdb::Vec3d(1.0, 2.0, 1.0));
    g->setTransform(xf);
    expectRefusedCollider("stretched", g, "not cubic");
}

TEST(SdfclothCliMeaning, SceneFarFromTheOrigin)
{
    // 1e5 m out, float positions are 7.8 mm apart: more than the 5 mm contact thickness.
    const std::string dir = test::scratchDir("cloth_cli_meaning_far");
    const std::string scene = dir + "/far.json";
    writeFile(scene, R"({"cloth": {"rectangle": {"columns": 5, "rows": 5, "center": [1e5, 1, 0]}},
        "effects": {"gravity": {}, "stretch": {}, "colliders": [{"sdf": {"plane": {}}}]}})");
    const auto r = runCommand({kExe, "simulate", scene, "-o", dir + "/out", "-q"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find(scene + ": cloth: the cloth reaches 1e+05 m from the origin"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out"));
}
