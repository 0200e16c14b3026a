// `sdfcloth compare` (tools/sdfcloth/compare.h) and the jitter output of `sdfcloth simulate`, as
// a user runs them: one short run per response, the files, the table, and bad input.
#include "util/run_command.h"
#include "util/test_paths.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::runCommand;

namespace {

const std::string kExe = SDFCLOTH_EXE;

std::size_t lineCount(const std::string& text)
{
    std::size_t n = 0;
    for (char c : text) n += c == '\n';
    return n;
}

} // namespace

TEST(SdfclothSimulateJitter, WritesJitterCsvAndASummaryLine)
{
    const std::string out = test::scratchDir("SimulateJitter") + "/run";
    const auto r = runCommand({kExe, "simulate", test::shippedScene("drag-plane.json"), "-o", out, "--frames", "60", "--threads", "2"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("jitter: 11 steps from 0.5 s"), std::string::npos) << r.out;
    const std::string csv = test::readFile(out + "/jitter.csv");
    EXPECT_EQ(csv.rfind("frame,time_s,contact_vertices,rms_normal_motion_m,peak_normal_motion_m,rms_phi_second_diff_m,"
                        "mean_tangential_motion_m,trace_phi_m,trace_x,trace_y,trace_z,max_penetration_m\n",
                        0),
              0u)
        << csv.substr(0, 200);
    EXPECT_EQ(lineCount(csv), 62u) << "header + frames 0..60";
}

TEST(SdfclothSimulateJitter, NoMetricsBlockNoJitterCsv)
{
    const std::string out = test::scratchDir("SimulateNoJitter") + "/run";
    const auto r = runCommand({kExe, "simulate", test::shippedScene("hang.json"), "-o", out, "--frames", "3", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(out + "/metrics.csv"));
    EXPECT_FALSE(fs::exists(out + "/jitter.csv"));
}

TEST(SdfclothCompare, RunsEveryResponseAndWritesTheTable)
{
    const std::string out = test::scratchDir("CompareDrag") + "/cmp";
    const auto r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json"), "-o", out, "--frames", "70", "--threads", "2"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* resp : {"pbd", "velocity", "split"}) {
        EXPECT_TRUE(fs::exists(out + "/" + resp + "/jitter.csv")) << resp;
        EXPECT_TRUE(fs::exists(out + "/" + resp + "/metrics.csv")) << resp;
        EXPECT_TRUE(fs::exists(out + "/" + resp + "/frame.0070.obj")) << resp;
    }
    EXPECT_NE(r.out.find("response   rms_n (m)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\nvelocity "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("velocity/split: normal motion RMS"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("pbd/split:"), std::string::npos) << r.out;
    const std::string csv = test::readFile(out + "/compare.csv");
    EXPECT_EQ(csv.rfind("response,steps,mean_contact_vertices,rms_normal_motion_m,", 0), 0u) << csv;
    EXPECT_EQ(lineCount(csv), 4u) << csv;
    EXPECT_NE(csv.find("\nsplit,21,"), std::string::npos) << csv;
    const std::string md = test::readFile(out + "/compare.md");
    EXPECT_NE(md.find("| velocity |"), std::string::npos) << md;
    EXPECT_NE(md.find("sdfcloth compare "), std::string::npos) << "the command line: " << md;
    // The picture needs Debian's python3 + matplotlib; without them the run still succeeds.
    if (fs::exists("/usr/bin/python3") && r.err.find("compare.png not drawn") == std::string::npos) {
        EXPECT_GT(fs::file_size(out + "/compare.png"), 10000u);
    }
}

TEST(SdfclothCompare, WithoutPythonItSaysSoAndStillWritesTheTable)
{
    const std::string out = test::scratchDir("CompareNoPython") + "/cmp";
    ::setenv("SDFCLOTH_PYTHON", "/nonexistent/python3", 1);
    const auto r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json"), "-o", out, "--frames", "55", "--responses",
                               "velocity,split", "--quiet"});
    ::unsetenv("SDFCLOTH_PYTHON");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("compare.png not drawn: /nonexistent/python3 not found"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "--quiet: " << r.out;
    EXPECT_TRUE(fs::exists(out + "/compare.csv"));
    EXPECT_TRUE(fs::exists(out + "/compare.md"));
    EXPECT_FALSE(fs::exists(out + "/compare.png"));
    EXPECT_FALSE(fs::exists(out + "/pbd")) << "only the responses asked for";
}

TEST(SdfclothCompare, BadInputIsAClearError)
{
    const std::string dir = test::scratchDir("CompareBad");
    // An unknown response: bad usage, nothing run.
    auto r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json"), "-o", dir + "/a", "--responses", "pbd,magic"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("unknown response 'magic'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/a"));
    r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json"), "-o", dir + "/b", "--responses", "split,split"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("'split' is named twice"), std::string::npos) << r.err;
    // A scene without a metrics.jitter block: bad input.
    r = runCommand({kExe, "compare", test::shippedScene("hang.json"), "-o", dir + "/c", "--frames", "2"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("compare needs a collider"), std::string::npos) << r.err;
    {
        std::ifstream in(test::shippedScene("drag-plane.json"));
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        const auto at = text.find(",\n  \"metrics\"");
        ASSERT_NE(at, std::string::npos);
        text = text.substr(0, at) + "\n}\n";
        std::ofstream(dir + "/nometrics.json") << text;
    }
    r = runCommand({kExe, "compare", dir + "/nometrics.json", "-o", dir + "/d", "--frames", "2"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("metrics.jitter: compare needs this block"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/d"));
    // A missing scene, a missing output parent.
    r = runCommand({kExe, "compare", dir + "/none.json", "-o", dir + "/e"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json"), "-o", dir + "/no/such/parent"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
    // No output folder: usage.
    r = runCommand({kExe, "compare", test::shippedScene("drag-plane.json")});
    EXPECT_EQ(r.exitCode, 2) << r.err;
}
