// sim/tethers.h: every free vertex stays within (1 + slack) of its rest path length from the
// nearest pinned vertex, whatever the load and substep; the anchors are all the pinned vertices
// however the scene lists its pins (one list or several give the same frames, bitwise); a
// scene that turns them off has none.
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/scene.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace sdfcloth; // Run is named in full: inside a TEST, Run is testing::Test::Run

namespace {

/// A 2 x `rows` strip, 0.05 m between rows, hanging in the xy plane from its top row (row 0:
/// vertices 0 and 1), 1 kg on each bottom vertex (the cloth weighs 5 g), at one substep of
/// 40 ms: one stretch sweep cannot hold it (without tethers it ends over 1.5 times its length).
std::string strip(int rows, const std::string& pins, const std::string& tethers)
{
    return R"({"frame_rate": 25, "substeps": 1, "frames": 40,
      "cloth": {"rectangle": {"width": 0.05, "height": )" +
           std::to_string(0.05 * (rows - 1)) + R"(, "columns": 2, "rows": )" + std::to_string(rows) +
           R"(, "center": [0, 1, 0], "u_axis": [1, 0, 0], "v_axis": [0, -1, 0]}},
      "material": {"point_masses": [{"grid_row": )" + std::to_string(rows - 1) + R"(, "mass": 1}]},
      "effects": {"gravity": {}, "stretch": {"iterations": 1, "strain_limit": false}, "pins": )" +
           pins + tethers + R"(}})";
}

std::vector<Vec3f> finalPositions(const std::string& json, std::string* explain = nullptr)
{
    sdfcloth::Run run(parseScene(json, "", "tethers.json"));
    if (explain) *explain = run.simulation().solver->explain();
    while (run.frame() < run.scene().frames) run.step();
    return run.simulation().state.x;
}

} // namespace

TEST(Tethers, HoldEveryVertexWithinItsSlackOfTheNearestPin)
{
    constexpr int kRows = 21;
    for (const float slack : {0.1f, 0.3f}) {
        const std::string json =
            strip(kRows, R"([{"grid_row": 0}])", R"(, "tethers": {"slack": )" + std::to_string(slack) + "}");
        const SceneDesc scene = parseScene(json, "", "tethers.json");
        sdfcloth::Run run(scene);
        const std::vector<Vec3f>& rest = run.model().rest.positions;
        // Row 0 is pinned; vertex (r, c) is tethered to (0, c): the straight path down its
        // column is the shortest along the edges (a diagonal only adds length).
        const auto top = [&](std::size_t v) { return v % 2; };
        float worst = 0.f;
        while (run.frame() < scene.frames) {
            run.step();
            const std::vector<Vec3f>& x = run.simulation().state.x;
            for (std::size_t v = 2; v < x.size(); ++v) {
                const float path = length(rest[v] - rest[top(v)]);
                worst = std::max(worst, length(x[v] - x[top(v)]) / path);
            }
        }
        EXPECT_LE(worst, 1.f + slack + 1e-4f) << "slack " << slack;
        EXPECT_GT(worst, 1.f + 0.5f * slack) << "slack " << slack << ": the load never reached the tethers";
    }
    // Off, the same strip stretches far past them.
    const std::vector<Vec3f> x = finalPositions(strip(kRows, R"([{"grid_row": 0}])", R"(, "tethers": false)"));
    EXPECT_GT(length(x.back() - x[1]), 1.5f * 0.05f * (kRows - 1));
}

TEST(Tethers, OnePinListOrSeveralGiveTheSameFramesBitwise)
{
    constexpr int kRows = 15;
    std::string one, two, off;
    const std::string on = R"(, "tethers": {})";
    const std::vector<Vec3f> a = finalPositions(strip(kRows, R"([{"vertices": [0, 1]}])", on), &one);
    const std::vector<Vec3f> b = finalPositions(strip(kRows, R"([{"vertices": [1]}, {"vertices": [0]}])", on), &two);
    EXPECT_EQ(a, b);
    EXPECT_NE(one.find("tethers"), std::string::npos) << one;
    EXPECT_NE(two.find("tethers"), std::string::npos) << two;
    // Pins alone add none: the scene names every effect it runs.
    const std::vector<Vec3f> c = finalPositions(strip(kRows, R"([{"vertices": [0, 1]}])", ""), &off);
    EXPECT_EQ(off.find("tethers"), std::string::npos) << off;
    EXPECT_EQ(c, finalPositions(strip(kRows, R"([{"vertices": [0, 1]}])", R"(, "tethers": false)")));
    EXPECT_NE(c, a);
}
