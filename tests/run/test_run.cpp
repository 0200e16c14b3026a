// run/run.h: a Run steps a scene as its built solver does, to the bit, numbers and times its
// frames, observes the scene's jitter meter, stops on non-finite positions with the CLI's
// message, and refuses a checkpoint of another cloth.
#include "util/test_paths.h"

#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

using namespace sdfcloth; // Run is named in full: inside a TEST, Run is testing::Test::Run

namespace {

const char* kDrape = R"({
  "frames": 20, "substeps": 4,
  "cloth": { "rectangle": { "width": 0.8, "height": 0.8, "columns": 13, "rows": 13, "center": [0, 0.36, 0] } },
  "effects": {
    "gravity": {}, "stretch": {}, "bending": {},
    "colliders": [ { "sdf": { "sphere": { "center": [0, 0, 0], "radius": 0.3 } } } ]
  },
  "metrics": { "jitter": { "vertex": 84, "start": 0.0 } }
})";

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

} // namespace

TEST(Run, StepsAsTheBuiltSolverDoesAndNumbersItsFrames)
{
    const SceneDesc scene = parseScene(kDrape, "", "drape.json");
    sdfcloth::Run run(scene);
    Simulation direct = buildSimulation(scene);
    EXPECT_EQ(run.frame(), 0);
    EXPECT_EQ(run.last().frame, 0);
    EXPECT_EQ(run.last().contacts, 0u) << "frame 0: nothing detected yet";
    ASSERT_NE(run.jitter(), nullptr) << "the scene names metrics.jitter";
    std::size_t contacts = 0;
    for (int k = 1; k <= 20; ++k) {
        const FrameMetrics& m = run.step();
        direct.solver->step(direct.state, direct.frameDt);
        ASSERT_TRUE(sameBits(run.simulation().state.x, direct.state.x)) << "frame " << k;
        ASSERT_TRUE(sameBits(run.simulation().state.v, direct.state.v)) << "frame " << k;
        EXPECT_EQ(m.frame, k);
        EXPECT_EQ(run.frame(), k);
        EXPECT_DOUBLE_EQ(m.time, direct.state.time);
        EXPECT_GT(m.stepSeconds, 0.0);
        contacts += m.contacts;
    }
    EXPECT_GT(contacts, 0u) << "the drape should reach the sphere";
    EXPECT_EQ(run.jitter()->steps().size(), 21u) << "one observation per frame, frame 0 included";
}

TEST(Run, NonFinitePositionsStopWithTheFrameAndVertex)
{
    sdfcloth::Run run(parseScene(kDrape, "", "drape.json"));
    run.throwIfNotFinite(); // frame 0 is fine
    run.simulation().state.x[7].y = NAN;
    run.step();
    EXPECT_TRUE(run.last().nonFinite);
    try {
        run.throwIfNotFinite();
        FAIL() << "no error";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("drape.json: frame 1: vertex "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("is not finite (NaN or inf)"), std::string::npos) << e.what();
    }
}

TEST(Run, RefusesTheCheckpointOfAnotherCloth)
{
    sdfcloth::Run small(parseScene(kDrape, "", "drape.json"));
    small.step();
    Checkpoint c;
    small.saveTo(c);
    EXPECT_EQ(c.frame, 1);
    std::string bigger = kDrape;
    bigger.replace(bigger.find("\"columns\": 13"), 13, "\"columns\": 15");
    sdfcloth::Run other(parseScene(bigger, "", "bigger.json"));
    try {
        other.restoreFrom(c, "ck.bin");
        FAIL() << "restored a 13 x 13 cloth's checkpoint into a 15 x 13 one";
    } catch (const CheckpointError& e) {
        EXPECT_EQ(e.kind(), CheckpointError::Kind::Mismatch);
        EXPECT_NE(std::string(e.what()).find("ck.bin"), std::string::npos) << e.what();
    }
}
