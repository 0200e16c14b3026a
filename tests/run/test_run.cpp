// run/run.h: a Run steps a scene as its built solver does, to the bit, numbers and times its
// frames, observes the scene's jitter meter, stops on non-finite positions with the CLI's
// message, and refuses a checkpoint of another cloth.
#include "util/test_paths.h"

#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <cstring>
#include <string>

using namespace sdfcloth; // Run is named in full: inside a TEST, Run is testing::Test::Run

namespace {

const char* kDrape = R"({
  "frames": 20, "substeps": 4,
  "cloth": { "rectangle": { "width": 0.8, "height": 0.8, "columns": 13, "rows": 13, "center": [0, 0.36, 0] } },
  "effects": {
    "gravity": {}, "stretch": {}, "bending": {},
    "colliders": [ { "sdf": { "sphere": { "center": [0, 0, 0], "radius": 0.3 } } } ]
  },
  "metrics": { "jitter": { "vertex": 84, "start": 0.0 } }
})";

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

} // namespace

TEST(Run, StepsAsTheBuiltSolverDoesAndNumbersItsFrames)
{
    const SceneDesc scene = parseScene(kDrape, "", "drape.json");
    sdfcloth::Run run(scene);
    Simulation direct = buildSimulation(scene);
    EXPECT_EQ(run.frame(), 0);
    EXPECT_EQ(run.last().frame, 0);
    EXPECT_EQ(run.last().contacts, 0u) << "frame 0: nothing detected yet";
    ASSERT_NE(run.jitter(), nullptr) << "the scene names metrics.jitter";
    std::size_t contacts = 0;
    for (int k = 1; k <= 20; ++k) {
        const FrameMetrics& m = run.step();
        direct.solver->step(direct.state, direct.frameDt);
        ASSERT_TRUE(sameBits(run.simulation().state.x, direct.state.x)) << "frame " << k;
        ASSERT_TRUE(sameBits(run.simulation().state.v, direct.state.v)) << "frame " << k;
        EXPECT_EQ(m.frame, k);
        EXPECT_EQ(run.frame(), k);
        EXPECT_DOUBLE_EQ(m.time, direct.state.time);
        EXPECT_GT(m.stepSeconds, 0.0);
        contacts += m.contacts;
    }
    EXPECT_GT(contacts, 0u) << "the drape should reach the sphere";
    EXPECT_EQ(run.jitter()->steps().size(), 21u) << "one observation per frame, frame 0 included";
}

TEST(Run, NonFinitePositionsStopWithTheFrameAndVertex)
{
    sdfcloth::Run run(parseScene(kDrape, "", "drape.json"));
    run.throwIfNotFinite(); // frame 0 is fine
    run.simulation().state.x[7].y = NAN;
    run.step();
    EXPECT_TRUE(run.last().nonFinite);
    try {
        run.throwIfNotFinite();
        FAIL() << "no error";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("drape.json: frame 1: vertex "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("is not finite (NaN or inf)"), std::string::npos) << e.what();
    }
}

TEST(Run, RefusesTheCheckpointOfAnotherCloth)
{
    sdfcloth::Run small(parseScene(kDrape, "", "drape.json"));
    small.step();
    Checkpoint c;
    small.saveTo(c);
    EXPECT_EQ(c.frame, 1);
    std::string bigger = kDrape;
    bigger.replace(bigger.find("\"columns\": 13"), 13, "\"columns\": 15");
    sdfcloth::Run other(parseScene(bigger, "", "bigger.json"));
    try {
        other.restoreFrom(c, "ck.bin");
        FAIL() << "restored a 13 x 13 cloth's checkpoint into a 15 x 13 one";
    } catch (const CheckpointError& e) {
        EXPECT_EQ(e.kind(), CheckpointError::Kind::Mismatch);
        EXPECT_NE(std::string(e.what()).find("ck.bin"), std::string::npos) << e.what();
    }
}

namespace {

/// A cloth dropped onto a box platform at y = 0 (0.6 m square top, friction 0.8), 100 Hz.
const char* kPlatform = R"({
  "frames": 160, "frame_rate": 100, "substeps": 10,
  "cloth": { "rectangle": { "width": 0.3, "height": 0.3, "columns": 11, "rows": 11, "center": [0, 0.008, 0] } },
  "material": { "friction": 0.8 },
  "effects": {
    "gravity": {}, "stretch": {}, "bending": {},
    "colliders": [ { "sdf": { "box": { "center": [0, -0.1, 0], "half_extents": [0.3, 0.1, 0.3] } } } ]
  }
})";

Vec3f centroid(const std::vector<Vec3f>& x)
{
    Vec3f c{};
    for (const Vec3f& p : x) c += p;
    return c / float(x.size());
}

} // namespace

TEST(Run, AHostDrivenColliderGivesTheFramesOfTheSameMotionAsKeys)
{
    // The platform turned and swung frame by frame from code, against the same poses written
    // as one key per frame: the same frames, to the bit.
    const auto pose = [](int k, Vec3f* t, Vec3f* r) {
        *t = {0.05f * std::sin(0.1f * float(k)), 0.f, 0.02f * float(k) / 40.f};
        *r = {0.f, 2.f * float(k), 0.5f * float(k)};
    };
    SceneDesc scene = parseScene(kPlatform, "", "platform.json");
    scene.frames = 40;
    SceneDesc keyed = scene;
    const float frameDt = scene.frameDtS();
    double t = 0.0;
    for (int k = 0; k <= scene.frames; ++k) {
        MotionKey key;
        key.timeS = t;
        pose(k, &key.translateM, &key.rotateDeg);
        keyed.effects.colliders[0].motion.push_back(key);
        t += double(frameDt); // as Solver::step advances the state's time
    }
    sdfcloth::Run driven(scene), written(keyed);
    for (int k = 0; k < scene.frames; ++k) {
        Vec3f tr, rot;
        pose(k + 1, &tr, &rot);
        driven.setColliderPose(0, tr, rot);
        driven.step();
        written.step();
        ASSERT_TRUE(sameBits(driven.simulation().state.x, written.simulation().state.x)) << "frame " << k + 1;
    }
    EXPECT_GT(written.last().contacts, 0u);
    EXPECT_EQ(driven.simulation().colliders[0]->settings().motion->keys().size(), std::size_t(scene.frames + 1));

    // Refused, with nothing changed: no such collider, a track with keys still ahead, a key
    // half a turn from the last.
    EXPECT_THROW(driven.setColliderPose(1, {}, {}), ValueError);
    sdfcloth::Run ahead(keyed);
    try {
        ahead.setColliderPose(0, {}, {});
        FAIL() << "a track with keys ahead took a host key";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("platform.json: collider 0: its track has keys up to"), std::string::npos)
            << e.what();
    }
    sdfcloth::Run fresh(scene);
    EXPECT_THROW(fresh.setColliderPose(0, {}, {0.f, 200.f, 0.f}), ValueError);
    EXPECT_FALSE(fresh.simulation().colliders[0]->settings().motion.has_value());
    fresh.setColliderPose(0, {}, {0.f, 100.f, 0.f});
    EXPECT_EQ(fresh.simulation().colliders[0]->settings().motion->keys().size(), 2u);
}

TEST(Run, AClothRidesAMovingPlatformWithItsFriction)
{
    // Friction acts on the velocity relative to the collider's surface: a cloth resting on a
    // platform that speeds up at 2 m/s^2 to 1 m/s (within what friction 0.8 can give, 7.8
    // m/s^2) goes with it, and so does one on a platform spinning up to 90 degrees/s; each
    // slips less than 1 % of the distance it is carried. Keys every frame (the motion's
    // derivative steps by 0.02 m/s a frame, not from 0 to 1 m/s at once).
    constexpr int kSettle = 30, kFrames = 160;
    for (const bool spin : {false, true}) {
        SceneDesc scene = parseScene(kPlatform, "", "platform.json");
        scene.frames = kFrames;
        const float frameDt = scene.frameDtS();
        // Platform position (m) or angle (degrees) at frame k.
        const auto travel = [&](int k) {
            const double a = spin ? 180.0 : 2.0, top = spin ? 90.0 : 1.0; // per s^2, per s
            const double ts = std::max(0, k - kSettle) * double(frameDt), ramp = top / a;
            return ts < ramp ? 0.5 * a * ts * ts : 0.5 * a * ramp * ramp + top * (ts - ramp);
        };
        double t = 0.0;
        for (int k = 0; k <= kFrames; ++k) {
            MotionKey key;
            key.timeS = t;
            if (spin) key.rotateDeg = {0.f, float(travel(k)), 0.f};
            else key.translateM = {float(travel(k)), 0.f, 0.f};
            scene.effects.colliders[0].motion.push_back(key);
            t += double(frameDt);
        }
        sdfcloth::Run run(scene);
        for (int k = 0; k < kSettle; ++k) run.step();
        const auto& x = run.simulation().state.x;
        // Where the cloth sits in the platform's own frame, now and after the ride.
        const auto local = [&](const sdfcloth::Run& r) {
            const RigidTransform tr = r.simulation().colliders[0]->transformAt(r.simulation().state.time);
            std::vector<Vec3f> p(x.size());
            for (std::size_t i = 0; i < x.size(); ++i) p[i] = tr.applyInverse(x[i]);
            return p;
        };
        const std::vector<Vec3f> before = local(run);
        for (int k = kSettle; k < kFrames; ++k) run.step();
        const std::vector<Vec3f> after = local(run);
        // Distance carried: the platform's travel at the cloth (for the spin, the arc at the
        // cloth's mean radius).
        double radius = 0.0;
        for (const Vec3f& p : before) radius += std::hypot(p.x, p.z);
        radius /= double(before.size());
        const double carried = spin ? travel(kFrames) * 3.14159265358979323846 / 180.0 * radius : travel(kFrames);
        float slip = 0.f;
        for (std::size_t i = 0; i < x.size(); ++i) slip = std::max(slip, length(after[i] - before[i]));
        std::printf("[ stats    ] %s platform: carried %.3f m, largest slip %.3g mm (%.3g %%)\n", spin ? "spinning" : "sliding",
                    carried, double(slip) * 1e3, 100.0 * double(slip) / carried);
        EXPECT_GT(carried, spin ? 0.1 : 0.9);
        EXPECT_LT(double(slip), 0.01 * carried) << (spin ? "spinning" : "sliding");
        EXPECT_LT(length(centroid(after) - centroid(before)), 0.01f * float(carried));
        EXPECT_EQ(run.last().nonFinite, 0u);
    }
}

TEST(Run, AHostSwapsAVdbColliderGridAndTheClothLeavesTheNewSolid)
{
    // A cloth resting on a sphere grid of radius 0.1 m; the host hands over a grid a frame,
    // each 2.5 mm larger, up to 0.15 m (a body swelling at 0.25 m/s): the cloth stays outside
    // each new solid, no faster than the same cloth on the sphere that keeps its size by more
    // than the depenetration cap (1 m/s), and rests on the last. A fog volume, or a grid for an
    // analytic collider, is refused and changes nothing.
    const std::string dir = test::scratchDir("Run.SwapGrid");
    initializeOpenVdb();
    const auto sphere = [](float r) {
        auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(r, openvdb::Vec3f(0.f), 0.005f);
        g->setName("body");
        return g;
    };
    writeVdb(dir + "/body.vdb", {sphere(0.1f)});
    const SceneDesc scene = parseScene(R"({
      "frames": 60, "frame_rate": 100, "substeps": 10,
      "cloth": { "rectangle": { "width": 0.4, "height": 0.4, "columns": 13, "rows": 13, "center": [0, 0.11, 0] } },
      "effects": { "gravity": {}, "stretch": {}, "bending": {},
                   "colliders": [ { "sdf": { "vdb": "body.vdb" } }, { "sdf": { "plane": { "offset": -0.5 } } } ] }
    })", dir, "swap.json");
    sdfcloth::Run run(scene), still(scene); // `still` keeps the 0.1 m sphere: the baseline
    for (int k = 0; k < 20; ++k) run.step(), still.step();
    const auto& x = run.simulation().state.x;
    const auto deepest = [&](float r) {
        float d = 1e9f;
        for (const Vec3f& p : x) d = std::min(d, length(p) - r);
        return d;
    };
    ASSERT_LT(deepest(0.15f), -0.03f) << "the cloth must start inside the new solid";
    const std::string before = run.simulation().colliders[0]->describe();
    openvdb::FloatGrid::Ptr fog = openvdb::FloatGrid::create(0.f);
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    fog->setName("density");
    try {
        run.setColliderGrid(0, fog, "the host's fog");
        FAIL() << "a fog volume was taken";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("swap.json: effects.colliders[0].sdf.vdb: the host's fog: grid \"density\" is not a level set"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(run.setColliderGrid(1, sphere(0.15f), "host"), ValueError); // the plane
    EXPECT_THROW(run.setColliderGrid(2, sphere(0.15f), "host"), ValueError);
    EXPECT_EQ(run.simulation().colliders[0]->describe(), before);
    float fastest = 0.f, fastestStill = 0.f, deepestWhileSwelling = 1.f;
    for (int k = 1; k <= 20; ++k) {
        const float r = 0.1f + 0.0025f * float(k);
        run.setColliderGrid(0, sphere(r), "host frame " + std::to_string(k));
        run.step();
        still.step();
        fastest = std::max(fastest, run.last().maxSpeed);
        fastestStill = std::max(fastestStill, still.last().maxSpeed);
        deepestWhileSwelling = std::min(deepestWhileSwelling, deepest(r));
    }
    for (int k = 40; k < 60; ++k) run.step();
    const float thickness = scene.effects.colliders[0].settings.detect.thickness;
    std::printf("[ stats    ] swelling: deepest vertex %.2f mm from each new sphere, fastest %.2f m/s (%.2f on the "
                "sphere that keeps its size); at rest after: %.2f mm from the 0.15 m sphere (shell %.1f mm)\n",
                double(deepestWhileSwelling) * 1e3, double(fastest), double(fastestStill), double(deepest(0.15f)) * 1e3,
                double(thickness) * 1e3);
    EXPECT_GT(deepestWhileSwelling, -0.0025f) << "no deeper than one frame's growth";
    // (Measured: 0.5-0.7 m/s over the baseline, the hanging sides swinging out; a grid that jumps
    // 5 cm in one frame launches them at 5.7 m/s, the jump's own speed.)
    EXPECT_LT(fastest, fastestStill + 1.f) << "pushed out within the depenetration cap's 1 m/s, not launched";
    EXPECT_GT(deepest(0.15f), thickness - 0.002f);
    EXPECT_EQ(run.last().nonFinite, 0u);
}

TEST(Run, AResumedRunForgetsTheHoldsOfAGridTheHostReplaced)
{
    // Culling's holds go into checkpoints, and a resumed run adopts them for its collider's
    // field: right for the scene's own grid, wrong for one a host handed over (the resumed
    // run starts from the scene's grid again). One substep a frame, so the last detection's
    // counts are the first after the resume.
    const std::string dir = test::scratchDir("Run.ResumeAfterSwap");
    initializeOpenVdb();
    auto body = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.1f, openvdb::Vec3f(0.f), 0.004f);
    writeVdb(dir + "/body.vdb", {body});
    const SceneDesc scene = parseScene(R"({
      "frames": 4, "frame_rate": 100, "substeps": 1,
      "cloth": { "rectangle": { "width": 0.4, "height": 0.4, "columns": 9, "rows": 9, "center": [0, 0.3, 0] } },
      "effects": { "colliders": [ { "sdf": { "vdb": "body.vdb" } } ] }
    })", dir, "resume.json");
    for (const bool swapped : {false, true}) {
        sdfcloth::Run first(scene);
        if (swapped) first.setColliderGrid(0, body, "host");
        first.step();
        first.step();
        EXPECT_GT(first.simulation().colliders[0]->stats().detect.elementsHeldClear, 0u);
        Checkpoint c;
        first.saveTo(c);
        sdfcloth::Run resumed(scene);
        resumed.restoreFrom(c, "resume.json");
        resumed.step();
        const std::size_t held = resumed.simulation().colliders[0]->stats().detect.elementsHeldClear;
        if (swapped) EXPECT_EQ(held, 0u) << "the replaced grid's holds were adopted";
        else EXPECT_GT(held, 0u) << "the scene's own grid keeps its holds across a resume";
    }
}
