// `sdfcloth simulate` as a user runs it: --explain, frames and metrics.csv, determinism across
// thread counts, bad scenes that create nothing, exit codes.
#include "util/run_command.h"
#include "util/test_paths.h"

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::runCommand;

namespace {

const std::string kExe = SDFCLOTH_EXE;

std::string scene(const std::string& name) { return test::sourceDir() + "/data/scenes/" + name; }

std::string readAll(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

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

} // namespace

TEST(SdfclothCli, ExplainListsExactlyTheScenesEffects)
{
    const auto r = runCommand({kExe, "simulate", scene("hang.json"), "--explain"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // hang.json names gravity, stretch, shear, bending, damping and one pin set; the builder's
    // fixed order puts damping last.
    const std::vector<std::string> expected = {"gravity:", "stretch:", "shear:", "bending:", "pins:", "damping:"};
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
    const auto r = runCommand({kExe, "simulate", scene("drape-sphere.json"), "-o", out, "--frames", "5"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err; // not a terminal: no progress bar
    // drape-sphere.json has output.every = 2: the rest frame, frames 2 and 4, and the last (5).
    EXPECT_EQ(filesIn(out), (std::set<std::string>{"frame.0000.obj", "frame.0002.obj", "frame.0004.obj",
                                                   "frame.0005.obj", "metrics.csv"}));
    // metrics.csv: the header and one row per simulated frame, frame 0 included.
    const std::vector<std::string> csv = lines(readAll(out + "/metrics.csv"));
    ASSERT_EQ(csv.size(), 7u) << readAll(out + "/metrics.csv");
    EXPECT_EQ(csv[0].rfind("frame,time_s,step_seconds,kinetic_energy_j,potential_energy_j,max_speed_m_per_s", 0), 0u);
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

    // --format ply overrides the scene; an existing folder is reused.
    const auto p = runCommand({kExe, "simulate", scene("drape-sphere.json"), "-o", out, "--frames", "2", "--format",
                               "ply", "--quiet"});
    ASSERT_EQ(p.exitCode, 0) << p.err;
    EXPECT_TRUE(p.out.empty()) << p.out;
    EXPECT_TRUE(fs::exists(out + "/frame.0002.ply"));
    EXPECT_EQ(loadMesh(out + "/frame.0002.ply").positions.size(), 41u * 41u);
    EXPECT_EQ(lines(readAll(out + "/metrics.csv")).size(), 4u);
}

TEST(SdfclothCli, FramesAreIdenticalForAnyThreadCount)
{
    const std::string dir = test::scratchDir("cloth_cli_threads");
    std::vector<std::string> outs;
    for (const char* threads : {"1", "2", "8"}) {
        const std::string out = dir + "/t" + threads;
        const auto r = runCommand(
            {kExe, "simulate", scene("drape-sphere.json"), "-o", out, "--frames", "6", "--threads", threads, "-q"});
        ASSERT_EQ(r.exitCode, 0) << threads << ": " << r.err;
        outs.push_back(out);
    }
    const std::set<std::string> names = filesIn(outs[0]);
    EXPECT_EQ(names.size(), 5u); // frames 0, 2, 4, 6 + metrics.csv
    for (const std::string& name : names) {
        if (name == "metrics.csv") continue; // has wall-clock times
        const std::string ref = readAll(outs[0] + "/" + name);
        for (std::size_t i = 1; i < outs.size(); ++i) {
            EXPECT_TRUE(readAll(outs[i] + "/" + name) == ref) << name << " differs in " << outs[i];
        }
    }
    EXPECT_EQ(filesIn(outs[1]), names);
    EXPECT_EQ(filesIn(outs[2]), names);
}

TEST(SdfclothCli, BadScenesExitOneAndCreateNothing)
{
    const std::string dir = test::scratchDir("cloth_cli_bad");
    const std::string good = readAll(scene("hang.json"));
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
    const auto noParent = runCommand({kExe, "simulate", scene("hang.json"), "-o", dir + "/a/b/out"});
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
        {kExe, "simulate", scene("hang.json")},                            // no -o
        {kExe, "simulate", scene("hang.json"), "-o", out, "--frames", "0"}, // not positive
        {kExe, "simulate", scene("hang.json"), "-o", out, "--frames", "x"},
        {kExe, "simulate", scene("hang.json"), "-o", out, "--format", "stl"},
        {kExe, "simulate", scene("hang.json"), "-o", out, "--threads", "-1"},
        {kExe, "simulate", scene("hang.json"), "-o", out, "--bogus"},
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
    EXPECT_EQ(filesIn(out), (std::set<std::string>{"frame.0000.obj", "metrics.csv"}));
    // metrics.csv keeps the bad frame's row: how many vertices, and the first.
    const std::vector<std::string> csv = lines(readAll(out + "/metrics.csv"));
    ASSERT_EQ(csv.size(), 3u);
    EXPECT_EQ(csv[2].rfind("1,", 0), 0u) << csv[2];
    EXPECT_EQ(csv[2].substr(csv[2].size() - 2), ",0") << csv[2];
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
    std::vector<std::string> l = lines(readAll(path));
    ASSERT_EQ(l.size(), 4u);
    EXPECT_EQ(l[0], MetricsCsvWriter::header());
    EXPECT_EQ(l[3], "2,0.02,0,0,0,0,0,");
    EXPECT_EQ(readAll(path).back(), '\n');
    m.frame = 5;
    m.nonFinite = 3;
    m.firstBadVertex = 17;
    csv.add(m);
    EXPECT_EQ(lines(readAll(path)).size(), 7u); // second checkpoint at 6 rows
    csv.flush();
    l = lines(readAll(path));
    ASSERT_EQ(l.size(), 7u);
    EXPECT_EQ(l[6].substr(l[6].size() - 5), ",3,17");
    EXPECT_EQ(csv.rows(), 6u);
    EXPECT_EQ(filesIn(dir).size(), 1u); // no temp files
    EXPECT_EQ(readAll(path), csv.text());
}
