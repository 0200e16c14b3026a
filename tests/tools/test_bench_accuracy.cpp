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
    // The mesh part too where the team meshes are (the bench says when it skips them).
    // A generous kill timeout: a shared CI machine under load runs it several times slower.
    const auto r = runCommand({kExe, "bench", "accuracy", "--quick", "--meshes", "-o", out, "--threads", "2"}, 1200.0);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::printf("bench accuracy --quick: %.1f s\n", seconds);
    // Not asserted: speed belongs in benchmarks, and a shared CI machine would make it flaky.
    // The time is recorded (about 77 s on 2 idle cores; the goal is under 2 minutes).
    ::testing::Test::RecordProperty("quick_seconds", std::to_string(seconds));

    const auto rows = readCsv(out + "/report.csv");
    ASSERT_FALSE(rows.empty());
    for (const char* col : {"scene", "knob", "value", "ms_per_frame", "detect_ms", "respond_ms", "solve_ms", "bake_ms",
                            "read_path", "band_voxels", "band_exterior_m", "sdf_rms_m", "sdf_max_voxels", "pen_max_m",
                            "solution_rms_m", "jitter_rms_m", "valid", "on_front"})
        EXPECT_TRUE(rows.front().count(col)) << col;
    // Stage times: each >= 0, detection measured (every run has a collider), and together at
    // most the frame time they split (they come from the same median run).
    for (const auto& row : rows) {
        if (row.at("finite") != "1") continue;
        const auto* p = &row;
        const double frame = num(p, "ms_per_frame"), d = num(p, "detect_ms"), rs = num(p, "respond_ms"),
                     s = num(p, "solve_ms");
        EXPECT_GT(d, 0.0) << row.at("scene") << " " << row.at("knob") << " " << row.at("value");
        EXPECT_GE(rs, 0.0);
        EXPECT_GE(s, 0.0);
        EXPECT_LE(d + rs + s, frame * (1.0 + 1e-5) + 1e-9) << row.at("scene") << " " << row.at("value");
    }
    const std::string md = test::readFile(out + "/report.md");
    for (const std::string s : {"drape-sphere", "hard-box-edge", "hard-cone", "drag-plane"}) {
        for (const char* knob : {"collider", "sampler", "read path", "band", "contacts", "optimizer", "iterations", "culling", "warm start", "substeps",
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
    // Read path: NanoVDB and the OpenVDB tree hold the same values, so the same run to the digit.
    for (const std::string s : {"drape-sphere", "hard-box-edge", "hard-cone", "drag-plane"}) {
        const auto* nano = find(rows, s, "read path", "nanovdb (grid 32)");
        const auto* tree = find(rows, s, "read path", "openvdb (grid 32)");
        ASSERT_TRUE(nano && tree) << s;
        for (const char* col : {"sdf_rms_m", "sdf_max_m", "solution_rms_m", "pen_max_m", "contact_rms_m"})
            EXPECT_EQ(nano->at(col), tree->at(col)) << s << " " << col;
    }
    // Band: half a voxel (2.3 mm at grid 128 on the sphere) is thinner than the 5 mm contact
    // shell, so the field saturates where the exact distance is still inside it; 6 voxels
    // cover the shell and read what the automatic band reads.
    {
        const auto* thin = find(rows, "drape-sphere", "band", "0.5 (grid 128)");
        const auto* wide = find(rows, "drape-sphere", "band", "6 (grid 128)");
        const auto* autoBand = find(rows, "drape-sphere", "band", "auto (grid 128)");
        ASSERT_TRUE(thin && wide && autoBand);
        EXPECT_LT(num(thin, "band_exterior_m"), 0.005);
        EXPECT_GT(num(thin, "sdf_max_m"), 0.001) << "a saturated band misses the shell by millimetres";
        EXPECT_GT(num(thin, "sdf_max_m"), 10.0 * num(autoBand, "sdf_max_m"));
        EXPECT_NEAR(num(wide, "sdf_max_m"), num(autoBand, "sdf_max_m"), 1e-6);
    }
    // Baked meshes vs their exact signed distance: errors a fraction of a voxel, falling in
    // world units with resolution, signs right.
    if (fs::is_directory(test::sharedMeshDir())) {
        const auto mrows = readCsv(out + "/meshes.csv");
        for (const std::string m : {"stanford-bunny", "fandisk", "teapot"}) {
            const std::map<std::string, std::string>*coarse = nullptr, *fine = nullptr;
            for (const auto& row : mrows) {
                if (row.at("mesh") != m) continue;
                if (row.at("cells") == "32") coarse = &row;
                if (row.at("cells") == "64") fine = &row;
            }
            ASSERT_TRUE(coarse && fine) << m;
            EXPECT_LT(num(fine, "rms"), num(coarse, "rms")) << m;
            for (const auto* row : {coarse, fine}) {
                EXPECT_LT(num(row, "rms_voxels"), 0.25) << m;
                EXPECT_LT(num(row, "max_voxels"), 1.5) << m;
                EXPECT_LE(num(row, "sign_errors"), 0.01 * num(row, "samples")) << m;
            }
        }
        EXPECT_NE(md.find("## Baked meshes vs exact distance"), std::string::npos);
    } else {
        EXPECT_NE(r.err.find("mesh part skipped"), std::string::npos) << r.err;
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
    EXPECT_EQ(plain.substeps, 20);
    // The parser records the file's own quality knobs, with their values, as an overlay.
    EXPECT_FALSE(plain.fileSubsteps);
    const ColliderQualityKnobs& fileKnobs = plain.effects.colliders[0].fileKnobs;
    EXPECT_EQ(fileKnobs.iterations, 7);
    EXPECT_FALSE(fileKnobs.contacts || fileKnobs.response || fileKnobs.optimizer || fileKnobs.culling);

    const auto with = [&](const std::string& extra) {
        return parseScene("{" + extra + base.substr(1), "", "s.json");
    };
    const QualitySettings draft = qualitySettings(QualityPreset::Draft);
    SceneDesc d = with(R"("quality": "draft", )");
    ASSERT_TRUE(d.quality);
    EXPECT_EQ(*d.quality, QualityPreset::Draft);
    EXPECT_EQ(d.substeps, draft.substeps);
    EXPECT_EQ(d.effects.colliders[0].settings.detect.set, ContactSet::Vertex) << "a plane is smooth at any cloth scale";
    EXPECT_EQ(d.effects.colliders[0].settings.detect.search.iterations, 7) << "the file's own key wins";
    SceneDesc e = with(R"("quality": "hero", "substeps": 3, )");
    EXPECT_EQ(e.substeps, 3) << "the file's own key wins";
    EXPECT_EQ(e.effects.colliders[0].settings.detect.search.optimizer, qualitySettings(QualityPreset::Hero).optimizer);
    // The command line (overrideFile) wins over the file.
    applyQualityPreset(e, QualityPreset::Draft, true);
    EXPECT_EQ(e.substeps, draft.substeps);
    EXPECT_EQ(e.effects.colliders[0].settings.detect.search.iterations, draft.iterations);
    // A preset applied under the file again gives the file's keys back.
    applyQualityPreset(e, QualityPreset::Production);
    EXPECT_EQ(e.substeps, 3);
    EXPECT_EQ(e.effects.colliders[0].settings.detect.search.iterations, 7);
    EXPECT_EQ(e.effects.colliders[0].settings.detect.search.optimizer, qualitySettings(QualityPreset::Production).optimizer);
    EXPECT_THROW(with(R"("quality": "best", )"), ValueError);
    EXPECT_EQ(qualityPresetFromString("production"), QualityPreset::Production);
    EXPECT_THROW(qualityPresetFromString("x"), ValueError);
    // The interpolation key: vdb colliders only.
    EXPECT_THROW(parseScene(R"({"cloth": {"rectangle": {}}, "effects": {"colliders": [
        {"sdf": {"plane": {}}, "interpolation": "triquadratic"}]}})",
                            "", "s.json"),
                 ValueError);
}

// The presets' contact set follows the solid's curvature at the cloth's scale: vertex contacts
// where a solid cannot reach between a triangle's vertices by more than a quarter of the
// thickness, vertex+edge+face where it can (sharp edges, tips, unknown shapes, small radii).
TEST(QualityPreset, ContactsFollowTheSolidsCurvature)
{
    const auto scene = [](const std::string& sdf, const std::string& cloth) {
        return parseScene(R"({"cloth": )" + cloth + R"(, "material": {"thickness": 0.005}, "effects": {"colliders": [
            {"sdf": )" + sdf + R"(}]}, "quality": "draft"})",
                          "", "s.json");
    };
    // 1 m, 41 x 41: cells 25 mm, circumradius 17.7 mm; sagitta over R = 0.3 m: 0.52 mm <= 1.25 mm.
    const std::string fine = R"({"rectangle": {"width": 1, "height": 1, "rows": 41, "columns": 41}})";
    // 1 m, 5 x 5: cells 250 mm, circumradius 177 mm; over R = 0.3 m: 52 mm, far beyond.
    const std::string coarse = R"({"rectangle": {"width": 1, "height": 1, "rows": 5, "columns": 5}})";
    const std::string sphere = R"({"sphere": {"center": [0, 0, 0], "radius": 0.3}})";
    const SceneDesc s = scene(sphere, fine);
    EXPECT_NEAR(qualityElementSagitta(s, s.effects.colliders[0]), 0.0177f * 0.0177f / 0.6f, 2e-5f);
    EXPECT_EQ(s.effects.colliders[0].settings.detect.set, ContactSet::Vertex);
    EXPECT_EQ(scene(sphere, coarse).effects.colliders[0].settings.detect.set, ContactSet::VertexEdgeFace);
    EXPECT_EQ(scene(R"({"plane": {}})", coarse).effects.colliders[0].settings.detect.set, ContactSet::Vertex);
    // A rod under the fine cloth: R = 1 cm reaches 16 mm between vertices.
    EXPECT_EQ(scene(R"({"capsule": {"a": [0, 0, -1], "b": [0, 0, 1], "radius": 0.01}})", fine).effects.colliders[0].settings.detect.set,
              ContactSet::VertexEdgeFace);
    for (const std::string sharp : {R"({"box": {"center": [0, 0, 0], "half_extents": [0.3, 0.3, 0.3]}})",
                                    R"({"cone": {"base": [0, 0, 0], "apex": [0, 0.3, 0], "base_radius": 0.2}})"})
        EXPECT_EQ(scene(sharp, fine).effects.colliders[0].settings.detect.set, ContactSet::VertexEdgeFace) << sharp;
    // A well-rounded box is as smooth as its rounding.
    EXPECT_EQ(scene(R"({"box": {"center": [0, 0, 0], "half_extents": [0.3, 0.3, 0.3], "rounding": 0.3}})", fine)
                  .effects.colliders[0]
                  .settings.detect.set,
              ContactSet::Vertex);
    // A contacts key of the file's own still wins.
    const SceneDesc given = parseScene(R"({"cloth": )" + fine + R"(, "effects": {"colliders": [
        {"sdf": )" + sphere + R"(, "contacts": "vertex+edge"}]}, "quality": "hero"})",
                                       "", "s.json");
    EXPECT_EQ(given.effects.colliders[0].settings.detect.set, ContactSet::VertexEdge);
}

TEST(QualityPreset, SimulateQualityFlag)
{
    const auto r = runCommand({kExe, "simulate", test::shippedScene("drape-sphere.json"), "--explain", "--quality", "draft"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const QualitySettings draft = qualitySettings(QualityPreset::Draft);
    EXPECT_NE(r.out.find(std::to_string(draft.iterations) + " iterations"), std::string::npos) << r.out;
    EXPECT_EQ(runCommand({kExe, "simulate", test::shippedScene("drape-sphere.json"), "--explain", "--quality", "best"}).exitCode, 2);
}
