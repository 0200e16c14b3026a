// Every seed and every kept crash input of each fuzz harness, through the harness's own body
// (fuzz/fuzz_entries.h), in a plain build: no crash, no exception other than the library's
// typed errors (which the body swallows), and under the per-input time limit tools/fuzz.sh
// gives libFuzzer (-timeout=10).
#include "fuzz_entries.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kFuzzDir = SDFCLOTH_FUZZ_DIR;

std::vector<fs::path> inputsOf(const std::string& harness)
{
    std::vector<fs::path> out;
    for (const char* kind : {"corpus", "regressions"}) {
        const fs::path dir = fs::path(kFuzzDir) / kind / harness;
        if (!fs::is_directory(dir)) continue;
        for (const auto& e : fs::directory_iterator(dir)) {
            if (e.is_regular_file() && e.path().filename() != "README.md") out.push_back(e.path());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

class FuzzRegressions : public testing::TestWithParam<std::string> {};

TEST_P(FuzzRegressions, EveryKeptInputRunsCleanlyAndInTime)
{
    const std::string harness = GetParam();
    const sdfcloth::fuzz::Entry entry = sdfcloth::fuzz::entryFor(harness);
    ASSERT_NE(entry, nullptr);
    const std::vector<fs::path> inputs = inputsOf(harness);
    EXPECT_FALSE(inputs.empty()) << "no seeds in fuzz/corpus/" << harness;
    for (const fs::path& p : inputs) {
        std::ifstream in(p, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const auto t0 = std::chrono::steady_clock::now();
        EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size())) << p;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_LT(s, 10.0) << p << " took " << s << " s";
    }
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzRegressions,
                         testing::Values("fuzz_mesh_obj", "fuzz_mesh_ply", "fuzz_mesh_stl", "fuzz_mesh_off",
                                         "fuzz_scene_json", "fuzz_vdb"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

// Without ASan the harness cannot tell a heap corruption from a clean refusal: the found
// crashes are also pinned to the refusal that fixed them.

/// loadMesh's FormatError message for a kept fuzz_mesh_ply input (copied under a .ply name);
/// empty, with a failure, if it loads or throws anything else.
std::string plyRefusal(const std::string& crash)
{
    const std::string path = kFuzzDir + "/regressions/fuzz_mesh_ply/" + crash;
    const std::string copy = fs::temp_directory_path() / ("sdfcloth-" + crash + ".ply");
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    std::string what;
    try {
        sdfcloth::loadMesh(copy);
        ADD_FAILURE() << crash << " loaded";
    } catch (const sdfcloth::FormatError& e) {
        what = e.what();
    }
    fs::remove(copy);
    return what;
}

TEST(FuzzRegressions, PlyWithAnElementDeclaredTwiceIsRefused)
{
    // assimp 5.2.5 corrupts its heap on such a header (ASan: new-delete-type-mismatch).
    const std::string what = plyRefusal("crash-da0c01c02d2949568736cd09b31910ad1c239af2");
    EXPECT_NE(what.find("element 'face' declared twice"), std::string::npos) << what;
}

TEST(FuzzRegressions, PlyWithAControlCharacterInItsHeaderIsRefused)
{
    // NULs in a header's names made assimp 5.2.5 ask for 80 GB (ASan: out of memory).
    const std::string what = plyRefusal("crash-3fbd6ac08f03ec95f29e2c657726f34423b6b191");
    EXPECT_NE(what.find("control character (byte 0) in header line 2"), std::string::npos) << what;
}

} // namespace
