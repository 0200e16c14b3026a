#include "util/test_paths.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace sdfcloth::test {

std::string sourceDir() { return SDFCLOTH_SOURCE_DIR; }
std::string sharedMeshDir() { return SDFCLOTH_SHARED_MESHES; }

std::string sharedMesh(const std::string& name)
{
    const fs::path p = fs::path(SDFCLOTH_SHARED_MESHES) / name;
    return fs::exists(p) ? p.string() : std::string();
}

std::string scratchDir(const std::string& testName)
{
    // ctest runs each TEST as its own process, in parallel: two TESTs asking for the same name
    // must not share (and wipe) one folder, so the running TEST's full name comes first.
    std::string owner;
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
        owner = std::string(info->test_suite_name()) + "." + info->name();
    else
        owner = "pid-" + std::to_string(::getpid());
    for (char& c : owner)
        if (c == '/' || c == ' ') c = '_';
    const fs::path p = fs::path(SDFCLOTH_BINARY_DIR) / "test-scratch" / owner / testName;
    fs::remove_all(p);
    fs::create_directories(p);
    return p.string();
}

std::string shippedScene(const std::string& name) { return sourceDir() + "/data/scenes/" + name; }

std::string readFile(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

std::vector<std::string> splitCsv(const std::string& line)
{
    std::vector<std::string> out;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.push_back("");
    return out;
}

std::string withoutStepSeconds(const std::string& metricsCsv)
{
    std::string out;
    for (const std::string& l : lines(metricsCsv)) {
        std::vector<std::string> cells = splitCsv(l);
        if (cells.size() > 2) cells.erase(cells.begin() + 2);
        for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
        out += "\n";
    }
    return out;
}

} // namespace sdfcloth::test
