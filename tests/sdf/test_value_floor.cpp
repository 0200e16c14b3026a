// VdbSdf::wsBoxAbove (src/sdf/value_floor.*): a lower bound of phi over boxes that sees past a
// saturated narrow band. It must never say "above" where some point of the box is below the
// level (checked by dense sampling, every read path and interpolation, rotated transforms), and
// it must say so for boxes well clear of the surface that a centre-phi test cannot cull.
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>

#include "util/random_points.h"

#include <gtest/gtest.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace sdfcloth;

namespace {

constexpr float kVoxel = 0.01f;
constexpr SdfInterpolation kInterps[] = {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline};
constexpr VdbReadPath kPaths[] = {VdbReadPath::NanoVdb, VdbReadPath::OpenVdb};

/// The least phi over a dense lattice of points in the box (corners and faces included).
float sampledMin(const Sdf& sdf, const BBox3f& b, int n)
{
    float lo = INFINITY;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k) {
                const Vec3f t(float(i) / float(n), float(j) / float(n), float(k) / float(n));
                const Vec3f p = b.min + Vec3f((b.max.x - b.min.x) * t.x, (b.max.y - b.min.y) * t.y, (b.max.z - b.min.z) * t.z);
                lo = std::min(lo, sdf.wsValue(p));
            }
    return lo;
}

/// A box at `center` with half-extent `half` per axis.
BBox3f boxAt(const Vec3f& center, float half)
{
    BBox3f b;
    b.expand(center - Vec3f(half, half, half));
    b.expand(center + Vec3f(half, half, half));
    return b;
}

} // namespace

TEST(ValueFloor, NeverSaysAboveWhereTheFieldIsBelow)
{
    // A torus and a box corner sampled into a 2-voxel band: saturated at 2 cm, so every box below
    // is larger than anything a centre test could clear.
    const TorusSdf torus({0.f, 0.f, 0.f}, 0.3f, 0.08f);
    const BoxSdf box({0.25f, -0.1f, 0.2f}, {0.15f, 0.12f, 0.1f});
    initializeOpenVdb();
    for (const Sdf* exact : {static_cast<const Sdf*>(&torus), static_cast<const Sdf*>(&box)}) {
        const openvdb::FloatGrid::Ptr grid = sampleSdfLevelSet(*exact, exact->wsBounds(), kVoxel, 2 * kVoxel, 2 * kVoxel);
        for (const SdfInterpolation interp : kInterps)
            for (const VdbReadPath path : kPaths) {
                const VdbSdf sdf(grid, VdbSdfSettings{interp, path});
                const std::vector<Vec3f> centers = test::randomPoints(3000, 0.5f, 11);
                std::mt19937 rng(5);
                std::uniform_real_distribution<float> half(0.002f, 0.04f), level(0.f, 0.015f);
                int above = 0, clear = 0, clearAbove = 0;
                for (const Vec3f& c : centers) {
                    const float h = half(rng), l = level(rng);
                    const BBox3f b = boxAt(c, h);
                    const bool says = sdf.wsBoxAbove(b, l);
                    if (says) {
                        ++above;
                        ASSERT_GE(sampledMin(sdf, b, 6), l) << exact->describe() << " box at " << c.x << " " << c.y << " " << c.z;
                    }
                    // Clear of the level by the stencil (2 voxels) and one floor block (2 voxels)
                    // per axis: the floor must see it, whatever the band.
                    if (exact->wsValue(c) > h * 1.7320508f + l + 4.f * 1.7320508f * kVoxel + kVoxel) {
                        ++clear;
                        clearAbove += says;
                    }
                }
                EXPECT_GT(above, 300) << exact->describe();
                EXPECT_EQ(clearAbove, clear) << exact->describe() << ": clear boxes the floor did not see";
            }
    }
}

TEST(ValueFloor, RotatedTransformsAndTilesInsideAreHonoured)
{
    initializeOpenVdb();
    openvdb::FloatGrid::Ptr grid =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.4f, openvdb::Vec3f(0.f), kVoxel, 2.f);
    // Rotated and shifted: world boxes map to slanted index boxes.
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(kVoxel);
    xf->preRotate(0.5, openvdb::math::Y_AXIS);
    xf->preRotate(0.3, openvdb::math::X_AXIS);
    xf->postTranslate(openvdb::Vec3d(0.1, -0.05, 0.02));
    grid->setTransform(xf);
    const VdbSdf sdf(grid);
    const std::vector<Vec3f> centers = test::randomPoints(2000, 0.7f, 3);
    int above = 0;
    for (const Vec3f& c : centers) {
        const BBox3f b = boxAt(c, 0.03f);
        if (!sdf.wsBoxAbove(b, 0.005f)) continue;
        ++above;
        ASSERT_GE(sampledMin(sdf, b, 6), 0.005f);
    }
    EXPECT_GT(above, 500);
    // The interior (tiles at -background) and a box that straddles the surface are never above
    // a positive level; far outside, every box is above the background's level.
    EXPECT_FALSE(sdf.wsBoxAbove(boxAt({0.1f, -0.05f, 0.02f}, 0.05f), 0.f));
    EXPECT_FALSE(sdf.wsBoxAbove(boxAt({0.5f, -0.05f, 0.02f}, 0.02f), 0.001f));
    EXPECT_TRUE(sdf.wsBoxAbove(boxAt({3.f, 2.f, 1.f}, 0.5f), 0.9f * float(sdf.background())));
    EXPECT_FALSE(sdf.wsBoxAbove(boxAt({3.f, 2.f, 1.f}, 0.5f), 1.1f * float(sdf.background())));
    // Empty and non-finite boxes say nothing.
    EXPECT_FALSE(sdf.wsBoxAbove(BBox3f{}, 0.f));
    EXPECT_FALSE(sdf.wsBoxAbove(boxAt({NAN, 0.f, 0.f}, 0.1f), 0.f));
}

TEST(ValueFloor, AnalyticShapesKnowNoBound)
{
    const SphereSdf s({0.f, 0.f, 0.f}, 0.3f);
    EXPECT_FALSE(s.wsBoxAbove(boxAt({2.f, 0.f, 0.f}, 0.1f), 0.f));
}
