#include "util/test_paths.h"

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
    const fs::path p = fs::path(SDFCLOTH_BINARY_DIR) / "test-scratch" / testName;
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

} // namespace sdfcloth::test
