// run/checkpoint.h: the file round-trips bitwise; truncated, corrupt, other-version and
// mismatched files are refused with typed errors; and a Run restored from a checkpoint (state,
// effect states, jitter meter; metrics text beside it) into a fresh build continues bitwise as
// the uninterrupted one (the guarantee `sdfcloth simulate --resume` rests on).
#include "util/test_paths.h"

#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <algorithm>

#include <cstring>
#include <fstream>

using namespace sdfcloth;

namespace {

using Kind = CheckpointError::Kind;

Checkpoint sample()
{
    Checkpoint c;
    c.scenePath = "/abs/scene.json";
    c.key.sceneHash = "xxh3-128:0123456789abcdef0123456789abcdef";
    c.key.inputs = {{"/abs/box.vdb", "xxh3-128:ffffffffffffffffffffffffffffffff"}};
    c.key.overrides = {{"frames", "50"}, {"format", "ply"}};
    c.frames = 50;
    c.frame = 20;
    c.framesWritten = 11;
    c.state.x = {{1.f, 2.f, 3.f}, {-0.f, 1e-38f, 3.4e38f}};
    c.state.v = {{0.1f, 0.2f, 0.3f}, {4.f, 5.f, 6.f}};
    c.state.xPrev = {{7.f, 8.f, 9.f}, {1.f / 3.f, 2.f, 1.f}};
    c.state.time = 0.2000000000001;
    c.effects = {{"gravity", ""}, {"collider", std::string("\0\1\2", 3)}};
    c.metricsCsv = "frame,...\n0,...\n";
    c.metricsRows = 1;
    c.jitter = "jitterbytes";
    return c;
}

bool bitwiseEqual(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0);
}

Kind kindOf(const std::string& bytes)
{
    try {
        parseCheckpointFile(bytes, "ck");
    } catch (const CheckpointError& e) {
        return e.kind();
    }
    ADD_FAILURE() << "parsed";
    return Kind::Mismatch;
}

} // namespace

TEST(Checkpoint, FileRoundTripsBitwise)
{
    const Checkpoint c = sample();
    const std::string path = test::scratchDir("checkpoint-roundtrip") + "/checkpoint.bin";
    writeCheckpoint(path, c);
    const Checkpoint r = readCheckpoint(path);
    EXPECT_EQ(r.scenePath, c.scenePath);
    EXPECT_EQ(r.key.sceneHash, c.key.sceneHash);
    EXPECT_EQ(r.key.inputs, c.key.inputs);
    EXPECT_EQ(r.key.overrides, c.key.overrides);
    EXPECT_EQ(r.frames, 50);
    EXPECT_EQ(r.frame, 20);
    EXPECT_EQ(r.framesWritten, 11);
    EXPECT_TRUE(bitwiseEqual(r.state.x, c.state.x));
    EXPECT_TRUE(bitwiseEqual(r.state.v, c.state.v));
    EXPECT_TRUE(bitwiseEqual(r.state.xPrev, c.state.xPrev));
    EXPECT_EQ(std::memcmp(&r.state.time, &c.state.time, sizeof(double)), 0);
    ASSERT_EQ(r.effects.size(), 2u);
    EXPECT_EQ(r.effects[1].name, "collider");
    EXPECT_EQ(r.effects[1].data, std::string("\0\1\2", 3));
    EXPECT_EQ(r.metricsCsv, c.metricsCsv);
    EXPECT_EQ(r.metricsRows, 1u);
    EXPECT_EQ(r.jitter, "jitterbytes");
    EXPECT_EQ(checkpointFileBytes(r), checkpointFileBytes(c));
}

TEST(Checkpoint, EveryTruncationIsRefusedAsTruncated)
{
    const std::string bytes = checkpointFileBytes(sample());
    for (std::size_t n = 8; n < bytes.size(); ++n) {
        EXPECT_EQ(kindOf(bytes.substr(0, n)), Kind::Truncated) << "cut at " << n << " of " << bytes.size();
    }
    EXPECT_EQ(kindOf(""), Kind::Truncated);
    EXPECT_EQ(kindOf("SDFC"), Kind::Truncated);
}

TEST(Checkpoint, EveryFlippedByteIsRefused)
{
    const std::string bytes = checkpointFileBytes(sample());
    for (std::size_t i = 0; i < bytes.size(); ++i) {
        std::string b = bytes;
        b[i] = char(b[i] ^ 0x20);
        EXPECT_THROW(parseCheckpointFile(b, "ck"), CheckpointError) << "byte " << i;
    }
    EXPECT_EQ(kindOf("not a checkpoint at all, just some text"), Kind::Corrupt);
    EXPECT_EQ(kindOf(bytes + "x"), Kind::Corrupt);
    std::string v = bytes;
    v[8] = char(kCheckpointVersion + 1); // another version
    EXPECT_EQ(kindOf(v), Kind::Version);
    std::string order = bytes;
    std::swap(order[12], order[15]);
    EXPECT_EQ(kindOf(order), Kind::Version);
}

TEST(Checkpoint, MissingFileIsAnIoError)
{
    EXPECT_THROW(readCheckpoint(test::scratchDir("checkpoint-missing") + "/checkpoint.bin"), IoError);
}

TEST(Checkpoint, KeyMismatchSaysWhatDiffers)
{
    const CheckpointKey a = sample().key;
    EXPECT_NO_THROW(checkCheckpointKey(a, a, "ck"));
    CheckpointKey b = a;
    b.sceneHash[12] = 'x';
    try {
        checkCheckpointKey(a, b, "ck");
        FAIL();
    } catch (const CheckpointError& e) {
        EXPECT_EQ(e.kind(), Kind::Mismatch);
        EXPECT_NE(std::string(e.what()).find("scene file changed"), std::string::npos) << e.what();
    }
    b = a;
    b.inputs[0].second = "xxh3-128:00000000000000000000000000000000";
    EXPECT_THROW(checkCheckpointKey(a, b, "ck"), CheckpointError);
    b = a;
    b.overrides.pop_back();
    try {
        checkCheckpointKey(a, b, "ck");
        FAIL();
    } catch (const CheckpointError& e) {
        EXPECT_NE(std::string(e.what()).find("format ply"), std::string::npos) << e.what();
    }
}

namespace {

// A drape over a sphere with a contact buffer too small (so the collider's overflow total,
// which metrics.csv reports, is state) and a jitter meter.
const char* kScene = R"({
  "frames": 30, "substeps": 4,
  "cloth": { "rectangle": { "width": 0.8, "height": 0.8, "columns": 17, "rows": 17, "center": [0, 0.36, 0] } },
  "effects": {
    "gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "damping": {},
    "colliders": [ { "sdf": { "sphere": { "center": [0, 0, 0], "radius": 0.3 } }, "max_contacts": 40 } ]
  },
  "metrics": { "jitter": { "vertex": 144, "start": 0.05 } }
})";

/// The scene's Run and the metrics.csv text `sdfcloth simulate` would write from it.
struct SimRun {
    Run run{parseScene(kScene, "", "resume.json")};
    MetricsCsvWriter csv{"unused.csv", 0};
    const Simulation& sim = run.simulation();
    JitterMeter* jitter = run.jitter();
    SimRun() { csv.add(run.last()); }
    void step() { csv.add(run.step()); }
};

} // namespace

TEST(Checkpoint, RestoredSimulationContinuesBitwise)
{
    SimRun whole;
    SimRun first;
    for (int k = 1; k <= 12; ++k) {
        whole.step();
        first.step();
    }
    Checkpoint c;
    c.frames = 30;
    first.run.saveTo(c);
    EXPECT_EQ(c.frame, 12);
    EXPECT_FALSE(c.jitter.empty());
    c.metricsCsv = first.csv.text();
    c.metricsRows = first.csv.rows();
    ASSERT_TRUE(std::any_of(c.effects.begin(), c.effects.end(), [](const EffectState& e) { return !e.data.empty(); }))
        << "the collider keeps its stats";
    const Checkpoint back = parseCheckpointFile(checkpointFileBytes(c), "ck");

    SimRun resumed; // a fresh build, as a resumed process has
    resumed.run.restoreFrom(back, "ck");
    EXPECT_EQ(resumed.run.frame(), 12);
    resumed.csv.restore(back.metricsCsv, std::size_t(back.metricsRows));
    for (int k = 13; k <= 30; ++k) {
        whole.step();
        resumed.step();
        ASSERT_TRUE(bitwiseEqual(whole.sim.state.x, resumed.sim.state.x)) << "frame " << k;
        ASSERT_TRUE(bitwiseEqual(whole.sim.state.v, resumed.sim.state.v)) << "frame " << k;
    }
    EXPECT_EQ(test::withoutStepSeconds(whole.csv.text()), test::withoutStepSeconds(resumed.csv.text()));
    EXPECT_EQ(whole.jitter->csv(), resumed.jitter->csv());
    EXPECT_EQ(whole.jitter->summary().describe(), resumed.jitter->summary().describe());
    EXPECT_GT(whole.sim.colliders[0]->stats().overflowTotal, 0u) << "the scene should overflow the buffer";
    EXPECT_EQ(whole.sim.colliders[0]->stats().overflowTotal, resumed.sim.colliders[0]->stats().overflowTotal);
}

TEST(Checkpoint, RestoreRefusesAnotherEffectList)
{
    SimRun r;
    std::vector<EffectState> states = saveEffectStates(*r.sim.solver);
    states.pop_back();
    EXPECT_THROW(restoreEffectStates(*r.sim.solver, states, "ck"), CheckpointError);
    states = saveEffectStates(*r.sim.solver);
    states[0].data = "junk"; // gravity keeps no state
    EXPECT_THROW(restoreEffectStates(*r.sim.solver, states, "ck"), FormatError);
    EXPECT_THROW(r.jitter->restoreState("short"), FormatError);
}
