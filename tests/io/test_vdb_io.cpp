#include "util/test_paths.h"

#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

openvdb::FloatGrid::Ptr smallSphere(const char* name)
{
    initializeOpenVdb();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.f, openvdb::Vec3f(0), 0.1f, 3.f);
    g->setName(name);
    return g;
}

template <typename E>
void expectThrowNaming(const std::string& path, const std::string& needle)
{
    try {
        readFloatGrid(path);
        ADD_FAILURE() << "expected an exception for " << path;
    } catch (const E& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path), std::string::npos) << what;
        EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
}

} // namespace

TEST(VdbIo, WritesAtomicallyAndReadsBack)
{
    const std::string dir = test::scratchDir("vdb_io_rw");
    const std::string path = dir + "/two.vdb";
    auto a = smallSphere("a");
    auto b = smallSphere("surface");
    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("velocity");
    writeVdb(path, openvdb::GridCPtrVec{vec, a, b});
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1); // no temp left
    EXPECT_EQ(readVdb(path).size(), 3u);
    EXPECT_EQ(readFloatGrid(path)->getName(), "a"); // first level set
    EXPECT_EQ(readFloatGrid(path, "surface")->activeVoxelCount(), b->activeVoxelCount());
    try {
        readFloatGrid(path, "missing");
        ADD_FAILURE();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("no float grid named 'missing'"), std::string::npos) << e.what();
    }
}

TEST(VdbIo, BadFilesGiveTypedErrorsNamingTheFile)
{
    const std::string dir = test::scratchDir("vdb_io_bad");
    expectThrowNaming<IoError>(dir + "/missing.vdb", "cannot open");

    std::ofstream(dir + "/empty.vdb").close();
    expectThrowNaming<FormatError>(dir + "/empty.vdb", "empty");

    std::ofstream(dir + "/junk.vdb") << "this is not a vdb file at all, just text\n";
    expectThrowNaming<FormatError>(dir + "/junk.vdb", "not a VDB file");

    const std::string good = dir + "/good.vdb";
    writeVdb(good, openvdb::GridCPtrVec{smallSphere("surface")});
    const auto size = fs::file_size(good);
    for (const double frac : {0.1, 0.5, 0.9, 0.99}) {
        const std::string cut = dir + "/cut" + std::to_string(int(frac * 100)) + ".vdb";
        fs::copy_file(good, cut);
        fs::resize_file(cut, std::uintmax_t(double(size) * frac));
        expectThrowNaming<FormatError>(cut, "cannot read VDB file");
    }

    auto vec = openvdb::Vec3SGrid::create();
    vec->setName("velocity");
    writeVdb(dir + "/novec.vdb", openvdb::GridCPtrVec{vec});
    expectThrowNaming<FormatError>(dir + "/novec.vdb", "no float grid");
}
