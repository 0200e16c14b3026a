#include "util/test_paths.h"

#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/hash.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {
std::string slurp(const std::string& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
std::size_t filesIn(const std::string& dir)
{
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}
} // namespace

TEST(AtomicFile, WritesContentAndLeavesNoTemp)
{
    const std::string dir = test::scratchDir("atomic_ok");
    const std::string path = dir + "/out.txt";
    writeFileAtomically(path, std::string("hello"));
    EXPECT_EQ(slurp(path), "hello");
    EXPECT_EQ(filesIn(dir), 1u);
}

TEST(AtomicFile, FailedWriteKeepsOldFileAndLeavesNoTemp)
{
    const std::string dir = test::scratchDir("atomic_fail");
    const std::string path = dir + "/out.txt";
    writeFileAtomically(path, std::string("old"));
    EXPECT_THROW(writeFileAtomically(path,
                                     [](const std::string& temp) {
                                         std::ofstream(temp) << "half";
                                         throw FormatError("boom");
                                     }),
                 FormatError);
    EXPECT_EQ(slurp(path), "old");
    EXPECT_EQ(filesIn(dir), 1u);
}

TEST(AtomicFile, MissingFolderIsAnIoErrorNamingThePath)
{
    try {
        writeFileAtomically("/nonexistent-dir-sdfcloth/x.txt", std::string("x"));
        FAIL() << "expected IoError";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-dir-sdfcloth/x.txt"), std::string::npos);
    }
}

TEST(Hash, ContentHashIsStableAndFileHashMatches)
{
    const std::string dir = test::scratchDir("hash");
    writeFileAtomically(dir + "/a.bin", std::string("abc"));
    const std::string h = contentHash("abc", 3);
    EXPECT_EQ(h.rfind("xxh3-128:", 0), 0u);
    EXPECT_EQ(h.size(), 9u + 32u);
    EXPECT_EQ(fileContentHash(dir + "/a.bin"), h);
    EXPECT_NE(contentHash("abd", 3), h);
    EXPECT_THROW(fileContentHash(dir + "/missing"), IoError);
}
