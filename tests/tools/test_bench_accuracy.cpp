// `sdfcloth bench accuracy --quick` (tools/sdfcloth/bench_accuracy.h) as CI runs it: the report's
// structure, and that error falls as grid resolution and iteration count rise (coarsest vs
// finest), so the report cannot silently rot. Plus the quality presets (scene key and
// `simulate --quality`).
#include "util/run_command.h"
#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::runCommand;

namespace {

const std::string kExe = SDFCLOTH_EXE;

/// report.csv as rows of column -> value (quoted fields hold no commas' meaning: unquoted here).
std::vector<std::map<std::string, std::string>> readCsv(const std::string& path)
{
    std::ifstream f(path);
    std::string line;
    std::vector<std::string> header;
    std::vector<std::map<std::string, std::string>> rows;
    const auto split = [](const std::string& l) {
        std::vector<std::string> out;
        std::string cur;
        bool quoted = false;
        for (char c : l) {
            if (c == '"') quoted = !quoted;
            else if (c == ',' && !quoted) {
                out.push_back(cur);
                cur.clear();
            } else cur += c;
        }
        out.push_back(cur);
        return out;
    };
    if (!std::getline(f, line)) return rows;
    header = split(line);
    while (std::getline(f, line)) {
        const std::vector<std::string> v = split(line);
        std::map<std::string, std::string> row;
        for (std::size_t i = 0; i < header.size() && i < v.size(); ++i) row[header[i]] = v[i];
        rows.push_back(row);
    }
    return rows;
}

const std::map<std::string, std::string>* find(const std::vector<std::map<std::string, std::string>>& rows,
                                               const std::string& scene, const std::string& knob,
                                               const std::string& value)
{
    for (const auto& r : rows)
        if (r.at("scene") == scene && r.at("knob") == knob && r.at("value") == value) return &r;
    return nullptr;
}

double num(const std::map<std::string, std::string>* r, const std::string& key) { return std::stod(r->at(key)); }

} // namespace

// The whole quick sweep over the four reference scenes, as CI runs it.
TEST(BenchAccuracy, QuickSweepWritesTheReportAndErrorFalls)
{
    const std::string out = test::scratchDir("BenchAccuracyQuick") + "/report";
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = runCommand({kExe, "bench", "accuracy", "--quick", "-o", out, "--threads", "2"});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::printf("bench accuracy --quick: %.1f s\n", seconds);
    // Not asserted: speed belongs in benchmarks, and a shared CI machine would make it flaky.
    // The time is recorded (about 77 s on 2 idle cores; the goal is under 2 minutes).
    ::testing::Test::RecordProperty("quick_seconds", std::to_string(seconds));

    const auto rows = readCsv(out + "/report.csv");
    ASSERT_FALSE(rows.empty());
    for (const char* col : {"scene", "knob", "value", "ms_per_frame", "sdf_rms_m", "sdf_max_voxels", "pen_max_m",
                            "solution_rms_m", "jitter_rms_m", "valid", "on_front"})
        EXPECT_TRUE(rows.front().count(col)) << col;
    const std::string md = test::readFile(out + "/report.md");
    for (const std::string s : {"drape-sphere", "hard-box-edge", "hard-cone", "drag-plane"}) {
        for (const char* knob : {"collider", "sampler", "contacts", "optimizer", "iterations", "culling", "substeps",
                                 "response", "preset"}) {
            bool any = false;
            for (const auto& row : rows) any = any || (row.at("scene") == s && row.at("knob") == knob);
            EXPECT_TRUE(any) << s << " " << knob;
        }
        EXPECT_NE(md.find("## " + s + "\n"), std::string::npos) << s;
        EXPECT_NE(md.find("### " + s + ": Pareto front"), std::string::npos) << s;
        EXPECT_NE(md.find("### " + s + ": presets"), std::string::npos) << s;
        // Something is on the front, and the reference (error 0 by definition) is valid.
        bool front = false;
        for (const auto& row : rows) front = front || (row.at("scene") == s && row.at("on_front") == "1");
        EXPECT_TRUE(front) << s;
        const auto* ref = find(rows, s, "reference", "finest");
        ASSERT_NE(ref, nullptr) << s;
        EXPECT_EQ(num(ref, "solution_rms_m"), 0.0);
        // Every preset holds the true surface within the thickness on every reference scene.
        for (const char* p : {"draft", "production", "hero"}) {
            const auto* row = find(rows, s, "preset", p);
            ASSERT_NE(row, nullptr) << s << p;
            EXPECT_EQ(row->at("valid"), "1") << s << " " << p;
        }
    }

    // Grid error falls with resolution (coarsest vs finest) on the curved and the sharp solid.
    for (const std::string s : {"drape-sphere", "hard-box-edge"}) {
        const auto* coarse = find(rows, s, "collider", "grid 32");
        const auto* fine = find(rows, s, "collider", "grid 128");
        ASSERT_TRUE(coarse && fine) << s;
        EXPECT_LT(num(fine, "sdf_rms_m"), 0.5 * num(coarse, "sdf_rms_m")) << s;
        EXPECT_LT(num(fine, "sdf_max_m"), num(coarse, "sdf_max_m")) << s;
    }
    // The contact points the search finds on the grid approach the brute-force minimum as the grid
    // is refined (the sphere: a curved surface the trilinear field flattens between voxels).
    {
        const auto* coarse = find(rows, "drape-sphere", "collider", "grid 32");
        const auto* fine = find(rows, "drape-sphere", "collider", "grid 128");
        EXPECT_LT(num(fine, "contact_rms_m"), num(coarse, "contact_rms_m"));
    }
    // Iterations: 40 find contact points at least as deep as 1 (coarsest vs finest), and the
    // contact set: vertices alone miss what faces find.
    for (const std::string s : {"drape-sphere", "hard-box-edge"}) {
        const auto* few = find(rows, s, "iterations", "1");
        const auto* many = find(rows, s, "iterations", "40");
        ASSERT_TRUE(few && many) << s;
        EXPECT_LE(num(many, "contact_rms_m"), num(few, "contact_rms_m")) << s;
        const auto* vertex = find(rows, s, "contacts", "vertex");
        const auto* full = find(rows, s, "contacts", "vertex+edge+face");
        EXPECT_LT(num(full, "contact_rms_m"), num(vertex, "contact_rms_m")) << s;
    }
    // The box edge passes between vertex contacts, the cone tip between edge contacts: the sweep
    // marks those runs not valid.
    EXPECT_EQ(find(rows, "hard-box-edge", "contacts", "vertex")->at("valid"), "0");
    EXPECT_EQ(find(rows, "hard-cone", "contacts", "vertex+edge")->at("valid"), "0");
    // Substeps: 20 is closer to the reference (20 substeps) than 1.
    for (const std::string s : {"drape-sphere", "hard-box-edge", "drag-plane"}) {
        const auto* few = find(rows, s, "substeps", "1");
        const auto* many = find(rows, s, "substeps", "20");
        ASSERT_TRUE(few && many) << s;
        EXPECT_LT(num(many, "solution_rms_m"), num(few, "solution_rms_m")) << s;
    }
    // The pictures, when python3-matplotlib is there (the command says when it is not).
    if (r.err.find("not drawn") == std::string::npos) {
        for (const std::string s : {"drape-sphere", "hard-box-edge", "hard-cone", "drag-plane"}) {
            EXPECT_TRUE(fs::exists(out + "/pareto-" + s + ".png")) << s;
            EXPECT_TRUE(fs::exists(out + "/knobs-" + s + ".png")) << s;
        }
    }
    EXPECT_FALSE(fs::exists(out + "/grids")) << "scratch grids are removed";
}

TEST(BenchAccuracy, BadInput)
{
    const std::string out = test::scratchDir("BenchAccuracyBad") + "/report";
    EXPECT_EQ(runCommand({kExe, "bench", "accuracy", "--quick"}).exitCode, 2) << "-o is required";
    EXPECT_EQ(runCommand({kExe, "bench", "accuracy", "no-such.json", "-o", out}).exitCode, 1);
    // A scene whose first collider has no exact distance (a .vdb) cannot be swept. The
    // shipped drape-box-vdb.json needs a bake (box.vdb, not in the repository): a copy runs
    // here beside a grid of its own.
    const std::string dir = test::scratchDir("BenchAccuracyBadVdb");
    fs::copy_file(test::shippedScene("drape-box-vdb.json"), dir + "/drape-box-vdb.json");
    const BoxSdf box({0.f, 0.f, 0.f}, {0.3f, 0.3f, 0.3f});
    writeVdb(dir + "/box.vdb", {sampleSdfLevelSet(box, box.wsBounds(), 0.02, 0.06, 0.06)});
    const auto r = runCommand({kExe, "bench", "accuracy", dir + "/drape-box-vdb.json", "-o", out, "--quick"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("analytic"), std::string::npos) << r.err;
}

TEST(QualityPreset, SceneKeyFillsOnlyWhatTheFileLeavesOut)
{
    const std::string base = R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
        {"sdf": {"plane": {}}, "search": {"iterations": 7}}]}})";
    SceneDesc plain = parseScene(base, "", "s.json");
    EXPECT_FALSE(plain.quality);
    EXPECT_EQ(plain.substeps, 5);

    const auto with = [&](const std::string& extra) {
        return parseScene("{" + extra + base.substr(1), "", "s.json");
    };
    const QualitySettings draft = qualitySettings(QualityPreset::Draft);
    SceneDesc d = with(R"("quality": "draft", )");
    ASSERT_TRUE(d.quality);
    EXPECT_EQ(*d.quality, QualityPreset::Draft);
    EXPECT_EQ(d.substeps, draft.substeps);
    EXPECT_EQ(d.effects.colliders[0].contacts, draft.contacts);
    EXPECT_EQ(d.effects.colliders[0].search.iterations, 7) << "the file's own key wins";
    SceneDesc e = with(R"("quality": "hero", "substeps": 3, )");
    EXPECT_EQ(e.substeps, 3) << "the file's own key wins";
    EXPECT_EQ(e.effects.colliders[0].search.optimizer, qualitySettings(QualityPreset::Hero).optimizer);
    // The command line (overrideGiven) wins over the file.
    applyQualityPreset(e, QualityPreset::Draft, true);
    EXPECT_EQ(e.substeps, draft.substeps);
    EXPECT_EQ(e.effects.colliders[0].search.iterations, draft.iterations);
    EXPECT_THROW(with(R"("quality": "best", )"), ValueError);
    EXPECT_EQ(qualityPresetFromString("production"), QualityPreset::Production);
    EXPECT_THROW(qualityPresetFromString("x"), ValueError);
    // The interpolation key: vdb colliders only.
    EXPECT_THROW(parseScene(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
        {"sdf": {"plane": {}}, "interpolation": "triquadratic"}]}})",
                            "", "s.json"),
                 ValueError);
}

TEST(QualityPreset, SimulateQualityFlag)
{
    const auto r = runCommand({kExe, "simulate", test::shippedScene("drape-sphere.json"), "--explain", "--quality", "draft"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const QualitySettings draft = qualitySettings(QualityPreset::Draft);
    EXPECT_NE(r.out.find(std::to_string(draft.iterations) + " iterations"), std::string::npos) << r.out;
    EXPECT_EQ(runCommand({kExe, "simulate", test::shippedScene("drape-sphere.json"), "--explain", "--quality", "best"}).exitCode, 2);
}
