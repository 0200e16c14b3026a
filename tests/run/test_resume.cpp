// run/resume.h: planResume reads a run folder's checkpoint and refuses every input that differs
// from the run's start (scene file, override) but the run's end, which may move past the
// checkpoint's frame; applyRunOverrides applies what runOverrides lists and refuses the rest.
#include "util/test_paths.h"

#include <sdfcloth/run/resume.h>
#include <sdfcloth/run/run_folder.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace sdfcloth; // Run is named in full: inside a TEST, Run is testing::Test::Run
namespace fs = std::filesystem;

namespace {

const char* kScene = R"({
  "frames": 6, "substeps": 2,
  "cloth": { "rectangle": { "width": 0.5, "height": 0.5, "columns": 6, "rows": 6, "center": [0, 0.32, 0] } },
  "effects": { "gravity": {}, "stretch": {},
               "colliders": [ { "sdf": { "sphere": { "center": [0, 0, 0], "radius": 0.3 } } } ] },
  "output": { "every": 2, "checkpoint_every": 2 }
})";

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// A finished run of the scene at `dir`/scene.json into `dir`/out, with these overrides.
std::string finishedRun(const std::string& dir, const RunOverrides& overrides)
{
    const std::string scenePath = dir + "/scene.json";
    write(scenePath, kScene);
    SceneDesc scene = loadScene(scenePath);
    applyRunOverrides(scene, overrides, scenePath);
    sdfcloth::Run run(scene);
    const std::string out = dir + "/out";
    RunFolder folder(run, out, RunFolder::Origin{fs::absolute(scenePath).string(), makeCheckpointKey(scenePath, scene, overrides)});
    EXPECT_TRUE(runToEnd(run, folder, nullptr));
    return out;
}

template <typename F>
void expectMismatch(F&& f, const std::string& says)
{
    try {
        f();
        ADD_FAILURE() << "no CheckpointError; expected one saying: " << says;
    } catch (const CheckpointError& e) {
        EXPECT_EQ(e.kind(), CheckpointError::Kind::Mismatch) << e.what();
        EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
}

} // namespace

TEST(RunOverrides, ListOnlyWhatIsGivenAndApplyIt)
{
    EXPECT_TRUE(runOverrides(0, "", "").empty());
    const RunOverrides o = runOverrides(9, "ply", "draft");
    EXPECT_EQ(o, (RunOverrides{{"frames", "9"}, {"format", "ply"}, {"quality", "draft"}}));
    SceneDesc scene = parseScene(kScene, "", "overrides.json");
    applyRunOverrides(scene, o, "overrides.json");
    EXPECT_EQ(scene.frames, 9);
    EXPECT_EQ(scene.output.format, OutputFormat::Ply);
    EXPECT_EQ(scene.quality, QualityPreset::Draft);
}

TEST(RunOverrides, AnUnknownOneOrABadValueIsAFormatErrorNamingIt)
{
    SceneDesc scene = parseScene(kScene, "", "overrides.json");
    for (const RunOverrides& bad : {RunOverrides{{"substeps", "3"}}, RunOverrides{{"format", "abc"}},
                                    RunOverrides{{"frames", "-2"}}, RunOverrides{{"frames", "1e3"}},
                                    RunOverrides{{"frames", "0"}}, RunOverrides{{"frames", ""}}}) {
        try {
            applyRunOverrides(scene, bad, "ck.bin");
            ADD_FAILURE() << bad[0].first << " = " << bad[0].second << " was taken";
        } catch (const FormatError& e) {
            const std::string m = e.what();
            EXPECT_EQ(m.rfind("ck.bin: ", 0), 0u) << m;
            EXPECT_NE(m.find("'" + bad[0].first + "'"), std::string::npos) << m;
        }
    }
    EXPECT_THROW(applyRunOverrides(scene, {{"quality", "superb"}}, "ck.bin"), Error);
}

TEST(PlanResume, AFinishedRunIsCompleteAndItsSceneComesFromTheCheckpoint)
{
    const std::string dir = test::scratchDir("resume-plan-complete");
    const std::string out = finishedRun(dir, {});
    const ResumePlan plan = planResume(out, "", {}, 0);
    EXPECT_TRUE(plan.complete());
    EXPECT_EQ(fs::path(plan.scenePath), fs::absolute(dir + "/scene.json"));
    EXPECT_EQ(plan.saved.frame, 6);
    EXPECT_EQ(plan.scene.frames, 6);
    EXPECT_EQ(plan.origin.key.sceneHash, plan.saved.key.sceneHash);
    // Given again, the run's own frames change nothing.
    EXPECT_TRUE(planResume(out, dir + "/scene.json", {{"frames", "6"}}, 6).complete());
}

TEST(PlanResume, FramesMoveTheEndPastTheCheckpointOnly)
{
    const std::string dir = test::scratchDir("resume-plan-frames");
    const std::string out = finishedRun(dir, {{"format", "ply"}});
    const ResumePlan longer = planResume(out, "", {}, 10);
    EXPECT_FALSE(longer.complete());
    EXPECT_EQ(longer.scene.frames, 10);
    EXPECT_EQ(longer.scene.output.format, OutputFormat::Ply); // the run's own override stays
    EXPECT_EQ(longer.origin.key.overrides, (RunOverrides{{"frames", "10"}, {"format", "ply"}}));
    expectMismatch([&] { planResume(out, "", {}, 4); }, "--frames 4: the run is already at frame 6");
}

TEST(PlanResume, OtherOverridesAChangedSceneOrNoCheckpointAreRefused)
{
    const std::string dir = test::scratchDir("resume-plan-refused");
    const std::string out = finishedRun(dir, {});
    expectMismatch([&] { planResume(out, "", {{"format", "ply"}}, 0); }, "--format ply differs from the overrides");
    expectMismatch([&] { planResume(out, "", {{"quality", "draft"}}, 0); }, "--quality draft differs");
    std::string text = kScene;
    text.replace(text.find("\"substeps\": 2"), 13, "\"substeps\": 3");
    write(dir + "/scene.json", text);
    expectMismatch([&] { planResume(out, "", {}, 0); }, "scene file changed");
    EXPECT_THROW(planResume(dir + "/nowhere", "", {}, 0), IoError);
    fs::remove(out + "/checkpoint.bin");
    try {
        planResume(out, "", {}, 0);
        ADD_FAILURE() << "resumed without a checkpoint";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("no checkpoint to resume from"), std::string::npos) << e.what();
    }
}
