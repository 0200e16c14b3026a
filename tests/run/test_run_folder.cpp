// run/run_folder.h: a run written into a folder has its frame files where output.every and the
// last frame put them, a metrics row per frame and a checkpoint at the last frame; one stopped
// by its progress callback keeps a checkpoint of the frame it stopped at, and resumed from it
// writes the frames and metrics of the uninterrupted run, bitwise; a frame that goes
// non-finite is not written, but its metrics row is; runFiles names exactly what a run
// writes, and removeRun removes only that.
#include "util/test_paths.h"

#include <sdfcloth/run/run_folder.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace sdfcloth; // Run is named in full: inside a TEST, Run is testing::Test::Run
namespace fs = std::filesystem;

namespace {

const char* kScene = R"({
  "frames": 12, "substeps": 4,
  "cloth": { "rectangle": { "width": 0.8, "height": 0.8, "columns": 11, "rows": 11, "center": [0, 0.34, 0] } },
  "effects": {
    "gravity": {}, "stretch": {}, "bending": {},
    "colliders": [ { "sdf": { "sphere": { "center": [0, 0, 0], "radius": 0.3 } } } ]
  },
  "metrics": { "jitter": { "vertex": 60 } },
  "output": { "every": 5, "checkpoint_every": 4 }
})";

SceneDesc scene() { return parseScene(kScene, "", "folder.json"); }

RunFolder::Origin origin() { return {"/abs/folder.json", CheckpointKey{"xxh3-128:0", {}, {}}}; }

std::vector<std::string> names(const std::string& dir)
{
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
}

} // namespace

TEST(RunFolder, WritesTheFramesMetricsAndCheckpointsTheSceneAsksFor)
{
    const std::string dir = test::scratchDir("run-folder-whole") + "/out";
    sdfcloth::Run run(scene());
    RunFolder folder(run, dir, origin());
    EXPECT_TRUE(runToEnd(run, folder, nullptr));
    EXPECT_EQ(names(dir), (std::vector<std::string>{"checkpoint.bin", "frame.0000.obj", "frame.0005.obj",
                                                    "frame.0010.obj", "frame.0012.obj", "jitter.csv", "metrics.csv"}));
    EXPECT_EQ(folder.framesWritten(), 4);
    EXPECT_EQ(test::lines(test::readFile(dir + "/metrics.csv")).size(), 1u + 13u) << "a header and frames 0..12";
    const Checkpoint c = readCheckpoint(dir + "/checkpoint.bin");
    EXPECT_EQ(c.frame, 12);
    EXPECT_EQ(c.frames, 12);
    EXPECT_EQ(c.framesWritten, 4);
    EXPECT_EQ(c.scenePath, "/abs/folder.json");
}

TEST(RunFolder, FrameFilesAreNumberedFromTheScenesStartFrame)
{
    const std::string dir = test::scratchDir("run-folder-start") + "/out";
    SceneDesc s = parseScene(std::string(kScene).replace(std::string(kScene).find("\"every\": 5"), 10,
                                                         "\"every\": 5, \"start_frame\": 1001"),
                             "", "folder.json");
    ASSERT_EQ(s.output.startFrame, 1001);
    sdfcloth::Run run(s);
    RunFolder folder(run, dir, origin());
    EXPECT_TRUE(runToEnd(run, folder, nullptr));
    // Run frames 0, 5, 10 and the last (12), each under its shot number.
    EXPECT_EQ(names(dir), (std::vector<std::string>{"checkpoint.bin", "frame.1001.obj", "frame.1006.obj",
                                                    "frame.1011.obj", "frame.1013.obj", "jitter.csv", "metrics.csv"}));
    EXPECT_EQ(RunFolder::runFiles(dir).size(), 7u);
}

TEST(RunFolder, PlyFramesCarryTheVelocitiesOfTheirFrame)
{
    const std::string dir = test::scratchDir("run-folder-ply") + "/out";
    SceneDesc s = scene();
    s.output.format = OutputFormat::Ply;
    sdfcloth::Run run(s);
    RunFolder folder(run, dir, origin());
    EXPECT_TRUE(runToEnd(run, folder, nullptr));
    const std::string bytes = test::readFile(dir + "/frame.0012.ply");
    const std::size_t start = bytes.find("end_header\n") + 11;
    ASSERT_NE(bytes.substr(0, start).find("property float vx"), std::string::npos);
    const std::vector<Vec3f>& v = run.simulation().state.v;
    float moving = 0.f;
    for (std::size_t i = 0; i < v.size(); ++i) {
        float f[3];
        std::memcpy(f, bytes.data() + start + 36 * i + 24, sizeof f);
        ASSERT_EQ((Vec3f{f[0], f[1], f[2]}), v[i]) << i;
        moving = std::max(moving, length(v[i]));
    }
    EXPECT_GT(moving, 0.f); // the cloth is still falling onto the sphere at frame 12
}

TEST(RunFolder, AStoppedRunResumesToTheUninterruptedFramesBitwise)
{
    const std::string base = test::scratchDir("run-folder-resume");
    const std::string whole = base + "/whole", parted = base + "/parted";
    {
        sdfcloth::Run run(scene());
        RunFolder folder(run, whole, origin());
        ASSERT_TRUE(runToEnd(run, folder, nullptr));
    }
    {
        sdfcloth::Run run(scene());
        RunFolder folder(run, parted, origin());
        // Stopped after frame 7: between the checkpoints of frames 4 and 8.
        EXPECT_FALSE(runToEnd(run, folder, [&](std::string_view, float) { return run.frame() < 7; }));
        EXPECT_EQ(run.frame(), 7);
    }
    const Checkpoint saved = readCheckpoint(parted + "/checkpoint.bin");
    EXPECT_EQ(saved.frame, 7) << "a stopped run checkpoints the frame it stopped at";
    {
        sdfcloth::Run run(scene());
        RunFolder folder(run, parted, origin(), saved);
        EXPECT_EQ(folder.firstFrame(), 7);
        EXPECT_EQ(run.frame(), 7);
        ASSERT_TRUE(runToEnd(run, folder, nullptr));
    }
    EXPECT_EQ(names(whole), names(parted));
    for (const std::string& f : names(whole)) {
        if (f == "metrics.csv" || f == "checkpoint.bin") continue; // metrics: clock; checkpoint: holds it
        EXPECT_EQ(test::readFile(whole + "/" + f), test::readFile(parted + "/" + f)) << f;
    }
    EXPECT_EQ(test::withoutStepSeconds(test::readFile(whole + "/metrics.csv")),
              test::withoutStepSeconds(test::readFile(parted + "/metrics.csv")));
}

TEST(RunFolder, ANonFiniteFrameIsNotWrittenButItsMetricsRowIs)
{
    const std::string dir = test::scratchDir("run-folder-nan") + "/out";
    sdfcloth::Run run(scene());
    RunFolder folder(run, dir, std::nullopt);
    run.step();
    folder.record();
    run.simulation().state.x[3].x = NAN;
    run.step();
    EXPECT_THROW(folder.record(), ValueError);
    EXPECT_EQ(names(dir), (std::vector<std::string>{"frame.0000.obj", "jitter.csv", "metrics.csv"}))
        << "no checkpoint without an origin; frame 2 not written";
    EXPECT_EQ(test::lines(test::readFile(dir + "/metrics.csv")).size(), 1u + 3u) << "frames 0, 1 and 2";
}

TEST(RunFolder, AFolderThatCannotBeCreatedIsAnIoError)
{
    const std::string dir = test::scratchDir("run-folder-parent") + "/missing/out";
    sdfcloth::Run run(scene());
    EXPECT_THROW(RunFolder(run, dir, std::nullopt), IoError);
}

TEST(RunFolder, RunFilesAreExactlyWhatARunWritesAndRemoveRunRemovesOnlyThem)
{
    const std::string dir = test::scratchDir("run-folder-files");
    EXPECT_TRUE(RunFolder::runFiles(dir + "/none").empty()); // no such folder
    const std::vector<std::string> run = {".metrics.csv.0123abcd.tmp", "checkpoint.bin", "frame.0000.obj", "frame.12345.ply",
                                          "jitter.csv", "metrics.csv"};
    const std::vector<std::string> other = {"frame.1.obj", "frame.0001.obj.bak", "metrics.csv.old", "notes.txt", "run.png"};
    for (const auto* list : {&run, &other})
        for (const std::string& n : *list) std::ofstream(dir + "/" + n) << n;
    fs::create_directory(dir + "/frame.0002.obj"); // a folder, not a frame file
    EXPECT_EQ(RunFolder::runFiles(dir), run);
    RunFolder::removeRun(dir);
    EXPECT_TRUE(RunFolder::runFiles(dir).empty());
    std::vector<std::string> left = other;
    left.push_back("frame.0002.obj");
    std::sort(left.begin(), left.end());
    EXPECT_EQ(names(dir), left);
}
