// contact/sweep.h: a point swept towards the contact shell stops where it reaches it from
// outside, moving in; one that starts on the shell and moves out, starts inside it, or never
// reaches it does not arrive; a grid and its reader give the same bits.
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/contact/sweep.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

using namespace sdfcloth;

namespace {

constexpr float kThickness = 0.005f;
const PlaneSdf kFloor({0.f, 1.f, 0.f}, 0.f);

bool sweep(const Sdf& sdf, const Vec3f& a, const Vec3f& motion, float* t, Vec3f* grad)
{
    return sweepPointToShell(sdf, a, motion, length(motion), kThickness, sdf.gradientBound(), t, grad);
}

} // namespace

TEST(Sweep, APointFallingOntoAPlaneStopsAtTheShell)
{
    float t = -1.f;
    Vec3f grad;
    // From 10 cm above the floor, 20 cm down: the shell (5 mm) is 95 mm along, t = 0.475.
    ASSERT_TRUE(sweep(kFloor, {0.f, 0.1f, 0.f}, {0.f, -0.2f, 0.f}, &t, &grad));
    const float y = 0.1f - 0.2f * t;
    EXPECT_GE(y, kThickness);
    EXPECT_LE(y, kThickness * (1.f + kSweepTolerance) + 1e-7f);
    EXPECT_GT(grad.y, 0.9f);
}

TEST(Sweep, APointOnTheShellMovingOutHasNotArrived)
{
    float t;
    Vec3f grad;
    // Left on the shell by a projection, pulled off by the cloth faster than the thickness.
    EXPECT_FALSE(sweep(kFloor, {0.f, kThickness, 0.f}, {0.f, 0.01f, 0.f}, &t, &grad));
    EXPECT_FALSE(sweep(kFloor, {0.f, kThickness * 1.01f, 0.f}, {0.02f, 0.01f, 0.f}, &t, &grad));
    // On the shell moving in, it has.
    ASSERT_TRUE(sweep(kFloor, {0.f, kThickness, 0.f}, {0.f, -0.01f, 0.f}, &t, &grad));
    EXPECT_EQ(t, 0.f);
}

TEST(Sweep, InsideTheShellOrNeverReachingItIsNoArrival)
{
    float t;
    Vec3f grad;
    EXPECT_FALSE(sweep(kFloor, {0.f, 0.5f * kThickness, 0.f}, {0.f, -0.01f, 0.f}, &t, &grad)) << "starts in contact";
    EXPECT_FALSE(sweep(kFloor, {0.f, 0.05f, 0.f}, {0.f, -0.03f, 0.f}, &t, &grad)) << "stops 2 cm above";
    EXPECT_FALSE(sweep(kFloor, {0.f, 0.05f, 0.f}, {0.3f, 0.f, 0.f}, &t, &grad)) << "parallel";
}

TEST(Sweep, AGridAndItsReaderGiveTheSameBits)
{
    const SphereSdf ball({0.f, 0.f, 0.f}, 0.1f);
    const float voxel = 0.004f;
    const VdbSdf grid(sampleSdfLevelSet(ball, ball.wsBounds(), voxel, 3 * voxel, 3 * voxel));
    std::unique_ptr<SdfReader> reader = grid.reader();
    ASSERT_TRUE(reader);
    int hits = 0;
    for (int k = 0; k < 20; ++k) {
        const Vec3f a{0.011f * k - 0.1f, 0.2f, 0.003f * k};
        const Vec3f motion{0.f, -0.25f, 0.001f * k};
        float t1 = 0.f, t2 = 0.f;
        Vec3f g1, g2;
        const bool h1 = sweep(grid, a, motion, &t1, &g1);
        const bool h2 = sweepPointToShell(*reader, a, motion, length(motion), kThickness, grid.gradientBound(), &t2, &g2);
        ASSERT_EQ(h1, h2) << k;
        if (!h1) continue;
        ++hits;
        EXPECT_EQ(std::memcmp(&t1, &t2, sizeof t1), 0) << k;
        EXPECT_EQ(std::memcmp(&g1, &g2, sizeof g1), 0) << k;
    }
    EXPECT_GT(hits, 10) << "most of the points pass over the ball";
}
