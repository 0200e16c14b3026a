// Where tests find their inputs and may put their outputs.
#pragma once

#include <string>
#include <vector>

namespace sdfcloth::test {

/// The repository root (for data/ and the shipped scenes and meshes).
std::string sourceDir();
/// ../shared/data/meshes beside the checkout, absolute; may not exist on a user's clone.
std::string sharedMeshDir();
/// sharedMeshDir()/name, or "" when the shared folder is missing.
std::string sharedMesh(const std::string& name);
/// A fresh, empty folder for this test's outputs, created on demand: under the build tree,
/// in a folder of the running TEST's own (Suite.Name), so TESTs run in parallel never share one.
std::string scratchDir(const std::string& testName);
/// sourceDir()/data/scenes/name: a scene shipped with the repository.
std::string shippedScene(const std::string& name);
/// The whole file, bytes as they are ("" when it cannot be read).
std::string readFile(const std::string& path);
/// text split at newlines (the newline dropped; no trailing empty line).
std::vector<std::string> lines(const std::string& text);
/// One CSV line split at commas (no quoting; a trailing comma gives a trailing empty cell).
std::vector<std::string> splitCsv(const std::string& line);
/// metrics.csv text without its wall-clock third column, step_seconds: what two runs that must
/// agree bitwise (a resume, the same run at another thread count) share.
std::string withoutStepSeconds(const std::string& metricsCsv);

} // namespace sdfcloth::test

/// Inside a TEST: skip (with the reason printed) when ../shared is missing.
#define SDFCLOTH_REQUIRE_SHARED()                                                         \
    do {                                                                                  \
        if (::sdfcloth::test::sharedMesh("SOURCES.md").empty())                           \
            GTEST_SKIP() << "../shared/data/meshes not found: shared-mesh tests skipped"; \
    } while (0)
