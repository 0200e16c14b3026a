// "Nothing lost": `sdfcloth simulate` and `sdfbake` killed with SIGKILL
// mid-write leave no partial file under a final name, and `sdfcloth simulate --resume out/`
// continues from out/checkpoint.bin to the same frames, byte for byte, as an uninterrupted run
// (metrics.csv too but for its wall-clock step_seconds column; jitter.csv exactly). A resume
// from a changed scene, other overrides or a damaged checkpoint is refused (exit 1).
#include "util/run_command.h"
#include "util/test_paths.h"

#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/io/vdb_io.h>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <thread>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::lines;
using test::runCommand;

namespace {

const std::string kSimExe = SDFCLOTH_EXE;
const std::string kBakeExe = SDFBAKE_EXE;

void writeFile(const std::string& path, const std::string& content) { std::ofstream(path, std::ios::binary) << content; }

std::map<std::string, std::string> filesIn(const std::string& dir)
{
    std::map<std::string, std::string> files;
    for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = test::readFile(e.path().string());
    return files;
}

bool isTempName(const std::string& name)
{
    static const std::regex temp(R"(\..+\.[0-9a-f]{8}\.tmp)");
    return std::regex_match(name, temp);
}

using Child = test::ChildProcess;

/// Polls `dir` until `ready(files)` holds (or `seconds` pass, or the child ends).
template <class F>
bool waitFor(Child& c, const std::string& dir, double seconds, F ready)
{
    const auto t0 = std::chrono::steady_clock::now();
    while (c.running() && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
        std::set<std::string> names;
        std::error_code ec;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            names.insert(it->path().filename().string());
        }
        if (ready(names)) return true;
    }
    return false;
}

int frameCount(const std::set<std::string>& names)
{
    int n = 0;
    for (const auto& s : names) n += s.rfind("frame.", 0) == 0 && !isTempName(s);
    return n;
}

bool anyTemp(const std::set<std::string>& names)
{
    for (const auto& s : names) {
        if (isTempName(s)) return true;
    }
    return false;
}

/// The scene the kill tests run: a drape over the baked box (a .vdb input) with a contact
/// buffer too small (the collider's overflow total is state), a jitter meter (its history is
/// state), frames written every 2nd and a checkpoint every 7th (so the killed run has written
/// frames past its last checkpoint, which the resume writes again).
std::string killScene(const std::string& dir, int frames)
{
    const std::string vdb = dir + "/box.vdb";
    if (!fs::exists(vdb)) {
        const auto r = runCommand({kBakeExe, test::sourceDir() + "/data/meshes/box.obj", "-o", vdb, "--resolution", "96",
                                   "--quiet", "--no-accuracy"});
        EXPECT_EQ(r.exitCode, 0) << r.err;
    }
    const std::string path = dir + "/scene.json";
    writeFile(path, R"({
  "frame_rate": 100, "frames": )" + std::to_string(frames) + R"(, "substeps": 4,
  "cloth": { "rectangle": { "width": 1.0, "height": 1.0, "columns": 31, "rows": 31, "center": [0, 0.62, 0] } },
  "material": { "thickness": 0.005, "friction": 0.4 },
  "effects": {
    "gravity": {}, "stretch": {}, "shear": {}, "bending": {}, "damping": {},
    "colliders": [ { "sdf": { "vdb": "box.vdb" }, "max_contacts": 150,
                     "motion": { "keys": [ { "time": 0, "translate": [0, 0.3, 0] } ] } } ]
  },
  "metrics": { "jitter": { "vertex": { "grid_row": 20, "grid_column": 20 }, "start": 0.1 } },
  "output": { "format": "obj", "every": 2, "checkpoint_every": 7 }
})");
    return path;
}

/// What a killed run left must be the reference's, file by file: no torn frame, only complete
/// metrics rows (each the reference's), temp files only under recognisable temp names.
void expectNothingPartial(const std::string& dir, const std::map<std::string, std::string>& ref, const std::string& when)
{
    for (const auto& [name, bytes] : filesIn(dir)) {
        if (isTempName(name)) continue; // a kill mid-write strands one; --resume removes it
        if (name == "checkpoint.bin") {
            EXPECT_NO_THROW(readCheckpoint(dir + "/" + name)) << when;
            continue;
        }
        ASSERT_TRUE(ref.count(name)) << when << ": unexpected file " << name;
        if (name == "metrics.csv") {
            const std::string got = test::withoutStepSeconds(bytes), want = test::withoutStepSeconds(ref.at(name));
            ASSERT_FALSE(bytes.empty()) << when;
            EXPECT_EQ(bytes.back(), '\n') << when << ": metrics.csv ends in a torn row";
            EXPECT_EQ(want.compare(0, got.size(), got), 0) << when << ": metrics.csv rows differ from the reference";
        } else if (name == "jitter.csv") {
            EXPECT_EQ(ref.at(name).compare(0, bytes.size(), bytes), 0) << when << ": jitter.csv is not a prefix";
            EXPECT_EQ(bytes.back(), '\n') << when;
        } else {
            EXPECT_EQ(bytes, ref.at(name)) << when << ": " << name << " differs from the uninterrupted run's";
        }
    }
}

} // namespace

TEST(Resume, KilledSimulateResumesToTheSameFramesBitwise)
{
    const std::string dir = test::scratchDir("resume-kill");
    const int frames = 120;
    const std::string scene = killScene(dir, frames);
    const std::string ref = dir + "/ref", out = dir + "/out";

    const auto r = runCommand({kSimExe, "simulate", scene, "-o", ref, "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::map<std::string, std::string> reference = filesIn(ref);
    ASSERT_EQ(reference.count("frame.0120.obj"), 1u);
    ASSERT_EQ(reference.count("jitter.csv"), 1u);
    ASSERT_EQ(reference.count("checkpoint.bin"), 1u);
    EXPECT_FALSE(anyTemp([&] {
        std::set<std::string> s;
        for (const auto& f : reference) s.insert(f.first);
        return s;
    }()));

    // Kill 1: as soon as a temp file shows after the first frames (a kill inside a write).
    // Kill 2 (a resumed run): after more frames, at whatever it is doing.
    int kills = 0;
    {
        Child c({kSimExe, "simulate", scene, "-o", out, "--quiet"});
        ASSERT_TRUE(c.started());
        const bool inWrite =
            waitFor(c, out, 60, [](const std::set<std::string>& n) { return frameCount(n) >= 6 && anyTemp(n); });
        kills += c.kill();
        std::printf("kill 1: %s, %d frame files\n", inWrite ? "inside a write" : "not inside a write",
                    frameCount([&] {
                        std::set<std::string> n;
                        for (const auto& f : filesIn(out)) n.insert(f.first);
                        return n;
                    }()));
    }
    expectNothingPartial(out, reference, "after kill 1");
    {
        Child c({kSimExe, "simulate", "--resume", out, "--quiet"});
        ASSERT_TRUE(c.started());
        waitFor(c, out, 60, [](const std::set<std::string>& n) { return frameCount(n) >= 30; });
        kills += c.kill();
    }
    expectNothingPartial(out, reference, "after kill 2");
    ASSERT_GE(kills, 1) << "the runs ended before they could be killed: make the scene longer";
    {
        const Checkpoint ck = readCheckpoint(out + "/checkpoint.bin");
        EXPECT_LT(ck.frame, frames) << "the last checkpoint should be mid-run";
        std::printf("after kill 2: checkpoint at frame %d\n", ck.frame);
    }

    const auto res = runCommand({kSimExe, "simulate", scene, "--resume", out});
    ASSERT_EQ(res.exitCode, 0) << res.err;
    EXPECT_NE(res.out.find("resumed   from checkpoint.bin at frame"), std::string::npos) << res.out;

    const std::map<std::string, std::string> got = filesIn(out);
    std::set<std::string> refNames, gotNames;
    for (const auto& f : reference) refNames.insert(f.first);
    for (const auto& f : got) gotNames.insert(f.first);
    EXPECT_EQ(gotNames, refNames) << "the resume removes stranded temp files and writes every frame";
    for (const auto& [name, bytes] : reference) {
        if (!got.count(name) || name == "checkpoint.bin") continue;
        if (name == "metrics.csv") {
            EXPECT_EQ(test::withoutStepSeconds(got.at(name)), test::withoutStepSeconds(bytes));
            EXPECT_EQ(lines(got.at(name)).size(), std::size_t(frames + 2));
        } else {
            EXPECT_EQ(got.at(name), bytes) << name << " differs from the uninterrupted run's";
        }
    }
    // The contact buffer overflowed, so the overflow total (collider state) was carried over.
    EXPECT_NE(lines(got.at("metrics.csv")).back().substr(lines(got.at("metrics.csv")).back().rfind(',') + 1), "0");

    // Resuming a finished run does nothing and says so.
    const auto again = runCommand({kSimExe, "simulate", "--resume", out});
    EXPECT_EQ(again.exitCode, 0) << again.err;
    EXPECT_NE(again.out.find("nothing to resume"), std::string::npos) << again.out;
}

TEST(Resume, InterruptedRunResumesFromItsLastFrame)
{
    // SIGINT (Ctrl-C) writes a checkpoint at the frame it stopped at, so nothing is redone.
    const std::string dir = test::scratchDir("resume-sigint");
    const std::string scene = killScene(dir, 100);
    const std::string ref = dir + "/ref", out = dir + "/out";
    ASSERT_EQ(runCommand({kSimExe, "simulate", scene, "-o", ref, "--quiet"}).exitCode, 0);
    {
        Child c({kSimExe, "simulate", scene, "-o", out, "--quiet"});
        waitFor(c, out, 60, [](const std::set<std::string>& n) { return frameCount(n) >= 10; });
        ASSERT_TRUE(c.running()) << "the run ended before it could be interrupted";
        c.signal(SIGINT);
        const int status = c.wait(120);
        ASSERT_TRUE(WIFEXITED(status));
        EXPECT_EQ(WEXITSTATUS(status), 130);
    }
    const Checkpoint ck = readCheckpoint(out + "/checkpoint.bin");
    EXPECT_GE(ck.frame, 18);
    EXPECT_LT(ck.frame, 100);
    EXPECT_EQ(test::withoutStepSeconds(test::readFile(out + "/metrics.csv")).size(), test::withoutStepSeconds(ck.metricsCsv).size())
        << "metrics.csv is flushed up to the checkpoint's frame";
    ASSERT_EQ(runCommand({kSimExe, "simulate", "--resume", out, "--quiet"}).exitCode, 0);
    for (const auto& [name, bytes] : filesIn(ref)) {
        if (name == "checkpoint.bin") continue;
        const std::string mine = test::readFile(out + "/" + name);
        if (name == "metrics.csv") EXPECT_EQ(test::withoutStepSeconds(mine), test::withoutStepSeconds(bytes));
        else EXPECT_EQ(mine, bytes) << name;
    }
}

TEST(Resume, ChangedSceneOrOverridesOrDamagedCheckpointIsRefused)
{
    const std::string dir = test::scratchDir("resume-refused");
    const std::string scene = killScene(dir, 20);
    const std::string out = dir + "/out";
    // 13 frames: the last is off the output.every = 2 grid, and written all the same.
    ASSERT_EQ(runCommand({kSimExe, "simulate", scene, "-o", out, "--quiet", "--frames", "13"}).exitCode, 0);

    // The scene path may be given again; unchanged, a finished run has nothing to do.
    auto r = runCommand({kSimExe, "simulate", scene, "--resume", out});
    EXPECT_EQ(r.exitCode, 0) << r.err;

    // Other overrides than the run's own.
    r = runCommand({kSimExe, "simulate", "--resume", out, "--format", "ply"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--format ply differs"), std::string::npos) << r.err;
    r = runCommand({kSimExe, "simulate", "--resume", out, "--frames", "13"});
    EXPECT_EQ(r.exitCode, 0) << r.err;

    // --frames moves the end: the finished 13-frame run extended to 20 is the 20-frame run,
    // bitwise (frames, metrics but its clock column, jitter); an end it has passed is refused.
    r = runCommand({kSimExe, "simulate", "--resume", out, "--frames", "20", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string whole = dir + "/whole";
    ASSERT_EQ(runCommand({kSimExe, "simulate", scene, "-o", whole, "--quiet", "--frames", "20"}).exitCode, 0);
    const auto extended = filesIn(out), straight = filesIn(whole);
    // The same files both ways: the finished run's frame 13, written off the output.every
    // grid, is gone.
    std::set<std::string> a, b;
    for (const auto& f : extended) a.insert(f.first);
    for (const auto& f : straight) b.insert(f.first);
    EXPECT_EQ(a, b);
    for (const auto& [name, bytes] : straight) {
        if (name == "checkpoint.bin") continue; // it records the run's own history (13, then 20 frames)
        ASSERT_TRUE(extended.count(name)) << name;
        if (name == "metrics.csv") EXPECT_EQ(test::withoutStepSeconds(extended.at(name)), test::withoutStepSeconds(bytes));
        else EXPECT_EQ(extended.at(name), bytes) << name;
    }
    r = runCommand({kSimExe, "simulate", "--resume", out, "--frames", "18"});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("--frames 18: the run is already at frame 20"), std::string::npos) << r.err;

    // A changed scene file (the stored path, or given again).
    std::string text = test::readFile(scene);
    text.replace(text.find("\"substeps\": 4"), 13, "\"substeps\": 5");
    writeFile(scene, text);
    r = runCommand({kSimExe, "simulate", "--resume", out});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("the scene file changed since the checkpoint was written"), std::string::npos) << r.err;
    r = runCommand({kSimExe, "simulate", scene, "--resume", out});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("scene file changed"), std::string::npos) << r.err;

    // Damaged checkpoints.
    const std::string ck = out + "/checkpoint.bin";
    const std::string good = test::readFile(ck);
    writeFile(ck, good.substr(0, good.size() / 2));
    r = runCommand({kSimExe, "simulate", "--resume", out});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 1;
    writeFile(ck, flipped);
    r = runCommand({kSimExe, "simulate", "--resume", out});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("corrupt"), std::string::npos) << r.err;
    fs::remove(ck);
    r = runCommand({kSimExe, "simulate", "--resume", out});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("no checkpoint"), std::string::npos) << r.err;

    // Usage: --resume takes the folder itself.
    r = runCommand({kSimExe, "simulate", "--resume", out, "-o", out});
    EXPECT_EQ(r.exitCode, 2);
    r = runCommand({kSimExe, "simulate"});
    EXPECT_EQ(r.exitCode, 2);
}

TEST(Resume, KilledBakeLeavesNoPartialVdb)
{
    // Killed at several moments (before, during and after its write), sdfbake leaves either no
    // out.vdb or the complete one: as long as the uninterrupted bake's (the bytes differ only
    // in the file's random UUID) and read back to the same grid.
    const std::string dir = test::scratchDir("resume-bake");
    const std::string mesh = test::sourceDir() + "/data/meshes/uv-sphere.obj";
    const std::string ref = dir + "/ref.vdb";
    const std::vector<std::string> args = {"--resolution", "128", "--quiet"};
    auto argv = [&](const std::string& out) {
        std::vector<std::string> a = {kBakeExe, mesh, "-o", out};
        a.insert(a.end(), args.begin(), args.end());
        return a;
    };
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = runCommand(argv(ref));
    const double bakeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string want = test::readFile(ref);
    ASSERT_FALSE(want.empty());
    const auto refGrid = readFloatGrid(ref);

    int duringWrite = 0, absent = 0, complete = 0;
    for (int i = 0; i < 8; ++i) {
        const std::string sub = dir + "/k" + std::to_string(i);
        fs::create_directories(sub);
        const std::string out = sub + "/out.vdb";
        Child c(argv(out));
        ASSERT_TRUE(c.started());
        if (i < 4) {
            // Inside the write: as soon as the temp file appears.
            if (waitFor(c, sub, 60, [](const std::set<std::string>& n) { return anyTemp(n); })) ++duringWrite;
        } else {
            const double at[4] = {0.3, 0.7, 1.5, 3.0}; // times the uninterrupted bake's
            std::this_thread::sleep_for(std::chrono::duration<double>(bakeSeconds * at[i - 4]));
        }
        c.kill();
        for (const auto& [name, bytes] : filesIn(sub)) {
            if (isTempName(name)) continue; // recognisable, never under the final name
            ASSERT_EQ(name, "out.vdb");
            EXPECT_EQ(bytes.size(), want.size()) << "kill " << i << ": out.vdb is not the complete bake";
            openvdb::FloatGrid::Ptr g;
            ASSERT_NO_THROW(g = readFloatGrid(out)) << "kill " << i;
            EXPECT_EQ(g->activeVoxelCount(), refGrid->activeVoxelCount()) << "kill " << i;
            EXPECT_EQ(g->evalActiveVoxelBoundingBox(), refGrid->evalActiveVoxelBoundingBox()) << "kill " << i;
        }
        fs::exists(out) ? ++complete : ++absent;
    }
    EXPECT_GE(duringWrite, 1) << "no kill landed inside the write";
    std::printf("sdfbake kills: %d inside the write, %d left no out.vdb, %d the complete one (bake %.2f s)\n",
                duringWrite, absent, complete, bakeSeconds);
}
