// sdfbake as a user runs it: outputs, summary, exit codes, bad input that loses nothing.
#include "util/run_command.h"
#include "util/test_paths.h"

#include <sdfcloth/io/vdb_io.h>

#include <gtest/gtest.h>

#include <openvdb/io/File.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace sdfcloth;
using test::runCommand;

namespace {

const std::string kExe = SDFBAKE_EXE;

std::string copyToScratch(const std::string& dir, const std::string& src)
{
    const std::string dst = dir + "/" + fs::path(src).filename().string();
    fs::copy_file(src, dst, fs::copy_options::overwrite_existing);
    return dst;
}

std::size_t filesIn(const std::string& dir)
{
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

void writeFile(const std::string& path, const std::string& content)
{
    std::ofstream(path, std::ios::binary) << content;
}

} // namespace

TEST(SdfbakeCli, BakesNextToTheMeshAndPrintsASummary)
{
    const std::string dir = test::scratchDir("cli_ok");
    const std::string mesh = copyToScratch(dir, test::sourceDir() + "/data/meshes/uv-sphere.obj");
    const auto r = runCommand({kExe, mesh, "--resolution", "64"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string vdb = dir + "/uv-sphere.vdb";
    ASSERT_TRUE(fs::exists(vdb));
    EXPECT_EQ(filesIn(dir), 2u); // mesh + vdb, no temp files
    for (const char* needle : {"triangles", "watertight", "flood fill", "voxels", "memory", "bake", "accuracy"}) {
        EXPECT_NE(r.out.find(needle), std::string::npos) << needle << "\n" << r.out;
    }
    EXPECT_TRUE(r.err.empty()) << r.err; // not a terminal: no progress bar

    // The file opens with OpenVDB's own reader.
    initializeOpenVdb();
    openvdb::io::File f(vdb);
    f.open();
    EXPECT_TRUE(f.hasGrid("surface"));
    f.close();

    const auto info = runCommand({kExe, "--info", vdb});
    ASSERT_EQ(info.exitCode, 0) << info.err;
    for (const char* needle : {"grid 'surface'", "level set", "sdfcloth:sign_method", "sdfcloth:source_hash",
                               "active voxels", "world bbox"}) {
        EXPECT_NE(info.out.find(needle), std::string::npos) << needle << "\n" << info.out;
    }
}

TEST(SdfbakeCli, OptionsReachTheBake)
{
    const std::string dir = test::scratchDir("cli_opts");
    const std::string out = dir + "/custom name.vdb";
    const auto r = runCommand({kExe, test::sourceDir() + "/data/meshes/box.obj", "-o", out, "--voxel-size", "0.02",
                               "--exterior-band", "2", "--interior-band", "4", "--sign", "winding", "--threads", "1",
                               "--no-accuracy"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto grid = readFloatGrid(out);
    EXPECT_NEAR(grid->voxelSize()[0], 0.02, 1e-12);
    EXPECT_FLOAT_EQ(grid->background(), 2 * 0.02f);
    EXPECT_EQ(grid->metaValue<std::string>("sdfcloth:sign_method"), "winding");
    EXPECT_EQ(r.out.find("accuracy"), std::string::npos);
    const auto q = runCommand({kExe, test::sourceDir() + "/data/meshes/box.obj", "-o", dir + "/q.vdb", "--quiet"});
    EXPECT_EQ(q.exitCode, 0);
    EXPECT_TRUE(q.out.empty());
}

TEST(SdfbakeCli, UsageErrorsExitTwo)
{
    const std::string box = test::sourceDir() + "/data/meshes/box.obj";
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{kExe}, {kExe, "--no-such-flag", box}, {kExe, box, "--resolution", "64", "--voxel-size", "0.1"},
          {kExe, box, "--sign", "sometimes"}, {kExe, box, "--band", "3", "--interior-band", "2"},
          {kExe, box, "--resolution", "many"}}) {
        const auto r = runCommand(args);
        EXPECT_EQ(r.exitCode, 2) << args.back() << ": " << r.err;
        EXPECT_FALSE(r.err.empty());
    }
    EXPECT_EQ(runCommand({kExe, "--help"}).exitCode, 0);
    EXPECT_EQ(runCommand({kExe, "--version"}).exitCode, 0);
}

TEST(SdfbakeCli, RangeErrorsSayWhatIsWrongInOneLineAndExitTwoLikeEveryFlagsValue)
{
    const std::string dir = test::scratchDir("cli_ranges");
    const std::string box = test::sourceDir() + "/data/meshes/box.obj";
    // A flag's value that is not > 0: usage (2), one line naming the flag.
    const auto zero = runCommand({kExe, box, "-o", dir + "/a.vdb", "--voxel-size", "0"});
    EXPECT_EQ(zero.exitCode, 2);
    EXPECT_NE(zero.err.find("--voxel-size: must be a number > 0, got '0'"), std::string::npos) << zero.err;
    EXPECT_LT(zero.err.size(), 200u) << zero.err; // no 309-digit range
    // --resolution's range is the bake's: 0 and 100000 are refused alike, as flags' values are
    // (2), naming the flag and the range.
    for (const char* res : {"0", "3", "100000", "99999999999999999999", "-4", "2.5"}) {
        const auto r = runCommand({kExe, box, "-o", dir + "/b.vdb", "--resolution", res});
        EXPECT_EQ(r.exitCode, 2) << res << ": " << r.err;
        EXPECT_NE(r.err.find("--resolution: must be a whole number in [4, 65536], got '" + std::string(res) + "'"),
                  std::string::npos)
            << r.err;
        EXPECT_LT(r.err.size(), 200u) << r.err;
        EXPECT_FALSE(fs::exists(dir + "/b.vdb"));
    }
    // A mesh that is not there is "not found", not a hashing failure.
    const auto missing = runCommand({kExe, dir + "/nope.obj", "-o", dir + "/c.vdb"});
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.err.find("nope.obj: file not found"), std::string::npos) << missing.err;
}

TEST(SdfbakeCli, BadInputExitsOneNamesTheFileAndWritesNothing)
{
    const std::string dir = test::scratchDir("cli_bad");
    const std::string good = copyToScratch(dir, test::sourceDir() + "/data/meshes/box.obj");
    std::string goodText;
    {
        std::ifstream in(good, std::ios::binary);
        goodText.assign(std::istreambuf_iterator<char>(in), {});
    }
    struct Case {
        std::string name, content;
    };
    const std::vector<Case> cases = {
        {"empty.obj", ""},
        {"garbage.obj", std::string("\x7f\x45\x4c\x46\x02\x01\x01\x00\xff\xfe\x00\x13garbage\x01\x02", 22)},
        {"garbage.stl", std::string(300, '\x07')},
        {"garbage.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 99999999\nproperty float x\nend_header\n\x01\x02"},
        {"truncated.obj", goodText.substr(0, goodText.size() / 3)},
        {"nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n"},
        {"novertices.obj", "v 0 0 0\nv 1 0 0\n"},
        {"badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
        {"mesh.xyz123", goodText},
    };
    for (const Case& c : cases) writeFile(dir + "/" + c.name, c.content);
    const std::size_t before = filesIn(dir);
    for (const Case& c : cases) {
        const std::string path = dir + "/" + c.name;
        const auto r = runCommand({kExe, path, "-o", dir + "/out.vdb"}, 60.0);
        EXPECT_FALSE(r.timedOut) << c.name;
        EXPECT_EQ(r.signal, 0) << c.name << " crashed";
        if (c.name == "truncated.obj" && r.exitCode == 0) {
            // A file cut at a line boundary can be a valid (smaller, open) mesh: that bakes.
            fs::remove(dir + "/out.vdb");
            continue;
        }
        EXPECT_EQ(r.exitCode, 1) << c.name << ": " << r.err;
        EXPECT_NE(r.err.find(path), std::string::npos) << c.name << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir + "/out.vdb")) << c.name;
    }
    EXPECT_EQ(filesIn(dir), before); // nothing written, no temp file left

    // Bad values and unreadable outputs: exit 1, the old output untouched.
    writeFile(dir + "/keep.vdb", "old");
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{"--voxel-size", "-1"}, {"--voxel-size", "nan"}, {"--voxel-size", "1e-7"},
          {"--band", "0.25"}}) {
        std::vector<std::string> args{kExe, good, "-o", dir + "/keep.vdb"};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = runCommand(args, 60.0);
        EXPECT_NE(r.exitCode, 0) << extra[1];
        EXPECT_FALSE(r.err.empty());
        std::ifstream in(dir + "/keep.vdb");
        EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "old") << extra[1];
    }
    const auto noDir = runCommand({kExe, good, "-o", dir + "/no/such/dir/x.vdb"});
    EXPECT_EQ(noDir.exitCode, 1);
    EXPECT_NE(noDir.err.find("does not exist"), std::string::npos) << noDir.err;
    const auto info = runCommand({kExe, "--info", dir + "/garbage.obj"});
    EXPECT_EQ(info.exitCode, 1);
    EXPECT_NE(info.err.find("not a VDB file"), std::string::npos) << info.err;
}

TEST(SdfbakeCliShared, EveryTeamMeshBakes)
{
    SDFCLOTH_REQUIRE_SHARED();
    const std::string dir = test::scratchDir("cli_shared");
    for (const auto& e : fs::directory_iterator(test::sharedMeshDir())) {
        if (e.path().extension() != ".obj") continue;
        const std::string out = dir + "/" + e.path().stem().string() + ".vdb";
        const auto r = runCommand({kExe, e.path().string(), "-o", out, "--resolution", "128"});
        EXPECT_EQ(r.exitCode, 0) << e.path() << ": " << r.err;
        EXPECT_TRUE(fs::exists(out)) << e.path();
        std::cout << r.out;
    }
}

// ---- inputs that parse but mean something wrong: exit 1, naming the file, nothing written

TEST(SdfbakeCliMeaning, ObjCutMidNumber)
{
    // The file cut mid-number and glued to the next line ("v 0.051750v 1 2"): assimp would
    // read a vertex; refused naming the file and the line.
    const std::string dir = test::scratchDir("cli_meaning_cut");
    writeFile(dir + "/cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.051750v 1 2\nf 1 2 3\n");
    const auto r = runCommand({kExe, dir + "/cut.obj", "-o", dir + "/cut.vdb"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find(dir + "/cut.obj"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("line 4"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/cut.vdb"));
}

TEST(SdfbakeCliMeaning, FlatSheetAskedForASignedBake)
{
    // One flat quad encloses no volume: the default sign (auto: winding numbers for a mesh that
    // is not watertight) and winding find no inside, and a cloth would pass through it. Refused
    // naming the mesh and what to do. (--sign flood is a forced choice: it bakes what the flood
    // fill gives, and the summary says the mesh is not watertight.)
    const std::string dir = test::scratchDir("cli_meaning_flat");
    writeFile(dir + "/sheet.obj", "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3\nf 1 3 4\n");
    for (const char* sign : {"auto", "winding"}) {
        const auto r = runCommand({kExe, dir + "/sheet.obj", "-o", dir + "/sheet.vdb", "--resolution", "32", "--sign", sign});
        EXPECT_EQ(r.exitCode, 1) << sign << ": " << r.err;
        EXPECT_NE(r.err.find("sheet.obj"), std::string::npos) << sign << ": " << r.err;
        EXPECT_NE(r.err.find("encloses no volume"), std::string::npos) << sign << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir + "/sheet.vdb")) << sign;
    }
}
