// Wedges (scene/wedge.h): --vary arguments, the combinations' order, their file references
// rewritten for the wedge folder, and the errors that name the key or the combination.
#include "util/test_paths.h"

#include <sdfcloth/scene/scene.h>
#include <sdfcloth/scene/wedge.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

void writeFile(const std::string& path, const std::string& content) { std::ofstream(path, std::ios::binary) << content; }

/// A 3 x 3 plane OBJ and a scene that drapes it (by a relative path) over an analytic sphere.
std::string writeScene(const std::string& dir)
{
    fs::create_directories(dir);
    std::string obj;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) obj += "v " + std::to_string(0.5 * c) + " 1 " + std::to_string(0.5 * r) + "\n";
    obj += "f 1 2 5\nf 1 5 4\nf 2 3 6\nf 2 6 5\nf 4 5 8\nf 4 8 7\nf 5 6 9\nf 5 9 8\n";
    writeFile(dir + "/cloth.obj", obj);
    const std::string scene = dir + "/scene.json";
    writeFile(scene, R"({"version": 1, "frames": 2, "cloth": {"mesh": {"path": "cloth.obj"}},
        "material": {"friction": 0.3},
        "effects": {"gravity": {}, "colliders": [{"sdf": {"sphere": {"center": [0.5, 0.5, 0.5], "radius": 0.3}}}]}})");
    return scene;
}

} // namespace

TEST(WedgeAxis, ValuesAreJsonOrTextAndBracketsKeepTheirCommas)
{
    const WedgeAxis a = parseWedgeAxis("effects.colliders[0].response=pbd,split");
    EXPECT_EQ(a.key, "effects.colliders[0].response");
    ASSERT_EQ(a.values.size(), 2u);
    EXPECT_EQ(a.values[0], Json("pbd"));
    EXPECT_EQ(a.values[1], Json("split"));
    const WedgeAxis b = parseWedgeAxis("effects.wind.velocity=[1, 0, 0],[0,0,2.5]");
    ASSERT_EQ(b.values.size(), 2u);
    EXPECT_EQ(b.values[0], Json::parse("[1, 0, 0]"));
    EXPECT_EQ(b.values[1], Json::parse("[0, 0, 2.5]"));
    const WedgeAxis c = parseWedgeAxis("material.friction=0.1,1e-3,\"a,b\"");
    ASSERT_EQ(c.values.size(), 3u);
    EXPECT_EQ(c.values[1], Json(1e-3));
    EXPECT_EQ(c.values[2], Json("a,b"));
    // Spaces around a value are not part of it.
    const WedgeAxis d = parseWedgeAxis("effects.colliders[0].response=pbd, split");
    EXPECT_EQ(d.values[1], Json("split"));
    for (const char* bad : {"material.friction", "material.friction=", "material.friction=0.1,,0.2", "=1",
                            "material..friction=1", "colliders[x].friction=1", "material.friction=1,1",
                            "material.friction=1, 1", "effects.wind.velocity=1],2"}) {
        try {
            parseWedgeAxis(bad);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
}

TEST(Wedges, EveryCombinationInOrderWithItsFilesFoundFromTheWedgeFolder)
{
    const std::string dir = test::scratchDir("wedge_combinations");
    const std::string scene = writeScene(dir);
    const std::vector<WedgeAxis> axes{parseWedgeAxis("material.friction=0.1,0.8"),
                                      parseWedgeAxis("effects.colliders[0].response=pbd,velocity,split"),
                                      parseWedgeAxis("effects.damping.coefficient=0.5")};
    const std::string out = dir + "/deeper/w";
    const std::vector<Wedge> w = makeWedges(scene, axes, out);
    ASSERT_EQ(w.size(), 6u);
    // The first axis varies slowest; a missing object ("damping") is created.
    EXPECT_EQ(w[0].values[0], Json(0.1));
    EXPECT_EQ(w[2].values[1], Json("split"));
    EXPECT_EQ(w[3].values[0], Json(0.8));
    EXPECT_EQ(w[3].values[1], Json("pbd"));
    EXPECT_EQ(w[5].scene["effects"]["colliders"][0]["response"], Json("split"));
    EXPECT_EQ(w[5].scene["effects"]["damping"]["coefficient"], Json(0.5));
    EXPECT_EQ(w[4].scene["material"]["friction"], Json(0.8));
    // The cloth's mesh, relative to the wedge folder.
    EXPECT_EQ(w[0].scene["cloth"]["mesh"]["path"], Json("../../cloth.obj"));
    const WedgeFiles files = writeWedges(w, axes, out, "sdfcloth", "-q", false);
    ASSERT_EQ(files.scenes.size(), 6u);
    // Each written scene reads as the base scene does, from its own folder.
    for (std::size_t i = 0; i < files.scenes.size(); ++i) {
        const SceneDesc d = loadScene(files.scenes[i]);
        ASSERT_EQ(d.files.size(), 1u);
        EXPECT_EQ(fs::canonical(d.files[0].second), fs::canonical(dir + "/cloth.obj"));
        EXPECT_EQ(d.files[0].first, "cloth.mesh.path");
    }
    const std::vector<std::string> manifest = test::lines(test::readFile(files.manifest));
    ASSERT_EQ(manifest.size(), 6u);
    EXPECT_EQ(manifest[1], "sdfcloth simulate '" + files.scenes[1] + "' -o '" + files.outputs[1] + "' -q");
    const std::vector<std::string> csv = test::lines(test::readFile(files.csv));
    ASSERT_EQ(csv.size(), 7u);
    EXPECT_EQ(csv[0], "wedge,scene,output,material.friction,effects.colliders[0].response,effects.damping.coefficient");
    EXPECT_EQ(csv[4], "3," + files.scenes[3] + "," + files.outputs[3] + ",0.8,pbd,0.5");
    // A second wedge into the same folder is refused, and replaces the first with --overwrite.
    EXPECT_THROW(writeWedges(w, axes, out, "sdfcloth", "", false), IoError);
    const std::vector<Wedge> two(w.begin(), w.begin() + 2);
    writeWedges(two, axes, out, "sdfcloth", "", true);
    EXPECT_FALSE(fs::exists(out + "/wedge.0002.json"));
    EXPECT_EQ(test::lines(test::readFile(files.manifest)).size(), 2u);
}

TEST(Wedges, ABadCombinationIsNamedByItsValues)
{
    const std::string dir = test::scratchDir("wedge_errors");
    const std::string scene = writeScene(dir);
    try {
        makeWedges(scene, {parseWedgeAxis("material.friction=0.2,-1")}, dir + "/w");
        ADD_FAILURE() << "accepted a negative friction";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("wedge 1 (material.friction = -1)"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("material.friction: must be"), std::string::npos) << e.what();
    }
    EXPECT_THROW(makeWedges(scene, {parseWedgeAxis("effects.colliders[3].friction=1")}, dir + "/w"), ValueError);
    EXPECT_THROW(makeWedges(scene, {parseWedgeAxis("frames.x=1")}, dir + "/w"), ValueError); // through a number
    EXPECT_THROW(makeWedges(scene, {parseWedgeAxis("frames=1,2"), parseWedgeAxis("frames=3")}, dir + "/w"), ValueError);
    EXPECT_THROW(makeWedges(scene, {}, dir + "/w"), ValueError);
    // A varied file is relative to the scene's folder, as in the scene; a missing one is named.
    EXPECT_THROW(makeWedges(scene, {parseWedgeAxis("cloth.mesh.path=cloth.obj,missing.obj")}, dir + "/w"), IoError);
}
