// VdbSdf::wsBoxFloor (src/sdf/value_floor.*, vdb_sdf.cpp): a lower bound of phi over boxes that
// sees past a saturated narrow band, and over small boxes is the least of the interpolant. It must never say "above" where some point of the box is below the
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

/// A random box near the surface of a sphere of radius `radius` m at the origin: centred 0.5 -
/// 2.5 voxels out, half-extents 0.05 - 0.95 voxels per axis. Draws from `rng` in a fixed order.
BBox3f boxNearSphere(std::mt19937& rng, float radius)
{
    std::uniform_real_distribution<float> u(-1.f, 1.f), half(0.05f * kVoxel, 0.95f * kVoxel);
    const float dx = u(rng), dy = u(rng), dz = u(rng), dr = u(rng);
    Vec3f c(dx, dy, dz);
    c = c * ((radius + kVoxel * (1.5f + dr)) / std::max(1e-3f, length(c)));
    const float hx = half(rng), hy = half(rng), hz = half(rng);
    return BBox3f{c - Vec3f(hx, hy, hz), c + Vec3f(hx, hy, hz)};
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

TEST(ValueFloor, APointIsTestedOverEveryVoxelItsKernelReads)
{
    // The index box is the kernel's own stencil, no wider: a box that is a single point p must
    // not say "above" a level just over phi(p), wherever p lies in its cell, on a cell face
    // (integer index) or where the B-spline's rounding turns (half-integer), on axis-aligned
    // and rotated grids, through both read paths.
    initializeOpenVdb();
    openvdb::FloatGrid::Ptr aligned =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.3f, openvdb::Vec3f(0.f), kVoxel, 2.f);
    openvdb::FloatGrid::Ptr rotated = aligned->deepCopy();
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(kVoxel);
    xf->preRotate(0.4, openvdb::math::Z_AXIS);
    xf->postTranslate(openvdb::Vec3d(0.013, -0.007, 0.021));
    rotated->setTransform(xf);
    // Far from the origin, rotated: indices near 2000 and world coordinates near 20 m, where a
    // rotated map's round-off is many times that of the index.
    const openvdb::Vec3f farCentre(20.f, -15.f, 12.f);
    openvdb::FloatGrid::Ptr distant = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.3f, farCentre, kVoxel, 2.f);
    openvdb::math::Transform::Ptr farXf = openvdb::math::Transform::createLinearTransform(kVoxel);
    farXf->preRotate(0.7, openvdb::math::Y_AXIS);
    farXf->preRotate(0.2, openvdb::math::X_AXIS);
    farXf->postTranslate(openvdb::Vec3d(3.1, -2.7, 5.3));
    distant->setTransform(farXf);
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> u(-0.36f, 0.36f);
    const float snaps[] = {0.f, 0.5f, 1e-6f, 0.5f - 1e-6f, 0.5f + 1e-6f, 1.f - 1e-6f};
    for (const openvdb::FloatGrid::Ptr& grid : {aligned, rotated, distant})
        for (const SdfInterpolation interp : kInterps)
            for (const VdbReadPath path : kPaths) {
                const VdbSdf sdf(grid, VdbSdfSettings{interp, path});
                const openvdb::Vec3d c = grid->transform().indexToWorld(
                    grid == distant ? openvdb::Vec3d(farCentre) / double(kVoxel) : openvdb::Vec3d(0.0));
                const Vec3f centre(float(c.x()), float(c.y()), float(c.z()));
                int tested = 0, tight = 0;
                for (int n = 0; n < 4000; ++n) {
                    // In the outer band of the sphere (r 0.3, 2 voxels wide). (One draw per
                    // statement: the order of a constructor's arguments is unspecified.)
                    const float dx = u(rng), dy = u(rng), dz = u(rng), dr = u(rng);
                    Vec3f p(dx, dy, dz);
                    p = centre + p * ((0.3f + 0.018f * (0.5f + dr / 0.72f)) / std::max(1e-3f, length(p)));
                    if (grid == aligned) {
                        // Put the point's index coordinates on a face or a rounding tie.
                        const float f = snaps[n % 6];
                        p = Vec3f((std::floor(p.x / kVoxel) + f) * kVoxel, (std::floor(p.y / kVoxel) + f) * kVoxel,
                                  (std::floor(p.z / kVoxel) + (n % 3 ? f : 0.25f)) * kVoxel);
                    }
                    const float phi = sdf.wsValue(p);
                    if (!(phi > 0.f) || phi >= 0.95f * float(sdf.background())) continue; // in the outer band
                    ++tested;
                    const float level = phi + 1e-4f * kVoxel;
                    BBox3f point;
                    point.expand(p);
                    ASSERT_FALSE(sdf.wsBoxAbove(point, level))
                        << "phi " << phi << " at " << p.x << " " << p.y << " " << p.z << ", level " << level;
                    // And no wider: it says "above" a level just under the least voxel of that
                    // stencil (floor(x) .. floor(x) + 1 trilinear, nearbyint(x) -/+ 1 B-spline).
                    const openvdb::Vec3d x = grid->transform().worldToIndex(openvdb::Vec3d(p.x, p.y, p.z));
                    const bool lin = interp == SdfInterpolation::Trilinear;
                    openvdb::Coord c0, c1;
                    for (int a = 0; a < 3; ++a) {
                        c0[a] = lin ? int(std::floor(x[a])) : int(std::nearbyint(x[a])) - 1;
                        c1[a] = lin ? c0[a] + 1 : c0[a] + 2;
                        // (A box this small is read voxel by voxel, through either read path.)
                    }
                    const auto acc = grid->getConstAccessor();
                    float least = INFINITY;
                    for (int i = c0.x(); i <= c1.x(); ++i)
                        for (int j = c0.y(); j <= c1.y(); ++j)
                            for (int k = c0.z(); k <= c1.z(); ++k) least = std::min(least, acc.getValue({i, j, k}));
                    // (Index coordinates within 1e-2 of a stencil boundary may round either way:
                    // the box is widened by a few ulps of the map's terms, 7e-3 voxel on the
                    // distant grid.)
                    bool nearTie = false;
                    for (int a = 0; a < 3; ++a) {
                        const double f = lin ? x[a] - std::floor(x[a]) : x[a] + 0.5 - std::floor(x[a] + 0.5);
                        nearTie = nearTie || f < 1e-2 || f > 1.0 - 1e-2;
                    }
                    // (Above 0.05 voxel the padding of the level, 1e-5 of it and of the voxel,
                    // stays inside the 0.1 % margin.)
                    if (least > 0.05f * kVoxel && !nearTie) {
                        ++tight;
                        EXPECT_TRUE(sdf.wsBoxAbove(point, 0.999f * least)) << "least " << least << " at " << p.x << " " << p.y << " " << p.z;
                    }
                }
                EXPECT_GT(tested, 300);
                EXPECT_GT(tight, 50);
            }
}

TEST(ValueFloor, ASmallTrilinearBoxIsBoundedByTheInterpolantOverItNotByItsVoxels)
{
    // Over a box of a few voxels the trilinear floor is the least of the interpolant over the
    // box itself (multilinear in each cell, so least at a corner of the box's part in a cell:
    // per axis the box's ends and the integers between), not the least voxel its stencil
    // reads, which lies up to a voxel beyond the box. Checked against phi at those points and
    // a dense lattice, through both read paths; most of these boxes, a voxel or so above the
    // surface, have a stencil voxel below the level that their floor clears.
    initializeOpenVdb();
    const openvdb::FloatGrid::Ptr grid =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.3f, openvdb::Vec3f(0.f), kVoxel, 3.f);
    for (const VdbReadPath path : kPaths) {
        const VdbSdf sdf(grid, VdbSdfSettings{SdfInterpolation::Trilinear, path});
        std::mt19937 rng(23);
        const auto acc = grid->getConstAccessor();
        int tested = 0, stencilBelow = 0;
        for (int n = 0; n < 3000; ++n) {
            const BBox3f b = boxNearSphere(rng, 0.3f);
            const Vec3f c = (b.min + b.max) * 0.5f;
            // The corners of the box's parts in the cells, per axis (index = world / voxel).
            float axes[3][4];
            int counts[3];
            for (int a = 0; a < 3; ++a) {
                const float lo = b.min[a], hi = b.max[a];
                int m = 0;
                axes[a][m++] = lo;
                for (float i = std::floor(lo / kVoxel) + 1.f; i * kVoxel < hi && m < 3; i += 1.f) axes[a][m++] = i * kVoxel;
                axes[a][m++] = hi;
                counts[a] = m;
            }
            float exact = INFINITY;
            for (int i = 0; i < counts[0]; ++i)
                for (int j = 0; j < counts[1]; ++j)
                    for (int k = 0; k < counts[2]; ++k)
                        exact = std::min(exact, sdf.wsValue(Vec3f(axes[0][i], axes[1][j], axes[2][k])));
            if (!(exact > 0.1f * kVoxel)) continue;
            ++tested;
            const float level = exact - 0.01f * kVoxel;
            const float floor = sdf.wsBoxFloor(b, level);
            ASSERT_GE(floor, level) << "a level just under phi's least over the box at " << c.x << " " << c.y << " " << c.z;
            ASSERT_LE(floor, exact + 1e-4f * kVoxel);
            ASSERT_LE(floor, sampledMin(sdf, b, 6));
            float stencil = INFINITY;
            for (int i = int(std::floor(b.min.x / kVoxel)); i <= int(std::floor(b.max.x / kVoxel)) + 1; ++i)
                for (int j = int(std::floor(b.min.y / kVoxel)); j <= int(std::floor(b.max.y / kVoxel)) + 1; ++j)
                    for (int k = int(std::floor(b.min.z / kVoxel)); k <= int(std::floor(b.max.z / kVoxel)) + 1; ++k)
                        stencil = std::min(stencil, acc.getValue({i, j, k}));
            stencilBelow += stencil < level;
        }
        EXPECT_GT(tested, 1000);
        EXPECT_GT(stencilBelow, tested / 2);
    }
}

TEST(ValueFloor, ASmallBSplineBoxIsBoundedByTheBezierNetOfItsCellsNotByItsVoxels)
{
    // Over a box of a few voxels the B-spline floor is the least control point of the Bezier
    // net of the quadratic restricted to the box's part of each cell, not the least voxel of the
    // stencil (whose outer voxels lie up to 1.5 voxels beyond the box). It never exceeds phi on
    // a dense lattice over the box, through both read paths, and clears far more of these
    // boxes, a voxel or so above the surface, than the stencil's voxels would.
    initializeOpenVdb();
    const openvdb::FloatGrid::Ptr grid =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.3f, openvdb::Vec3f(0.f), kVoxel, 3.f);
    for (const VdbReadPath path : kPaths) {
        const VdbSdf sdf(grid, VdbSdfSettings{SdfInterpolation::TriquadraticBSpline, path});
        std::mt19937 rng(29);
        const auto acc = grid->getConstAccessor();
        int tested = 0, cleared = 0, stencilCleared = 0;
        for (int n = 0; n < 3000; ++n) {
            const BBox3f b = boxNearSphere(rng, 0.3f);
            const Vec3f c = (b.min + b.max) * 0.5f;
            const float dense = sampledMin(sdf, b, 6);
            if (!(dense > 0.3f * kVoxel)) continue;
            ++tested;
            const float level = dense - 0.25f * kVoxel;
            const float floor = sdf.wsBoxFloor(b, level);
            ASSERT_LE(floor, dense) << "a bound above phi at " << c.x << " " << c.y << " " << c.z;
            cleared += floor >= level;
            float stencil = INFINITY;
            for (int i = int(std::nearbyint(b.min.x / kVoxel)) - 1; i <= int(std::nearbyint(b.max.x / kVoxel)) + 1; ++i)
                for (int j = int(std::nearbyint(b.min.y / kVoxel)) - 1; j <= int(std::nearbyint(b.max.y / kVoxel)) + 1; ++j)
                    for (int k = int(std::nearbyint(b.min.z / kVoxel)) - 1; k <= int(std::nearbyint(b.max.z / kVoxel)) + 1; ++k)
                        stencil = std::min(stencil, acc.getValue({i, j, k}));
            stencilCleared += stencil >= level;
        }
        EXPECT_GT(tested, 1000);
        EXPECT_GT(cleared, stencilCleared + tested / 4) << cleared << " of " << tested << " cleared, " << stencilCleared << " by the voxels";
    }
}

TEST(ValueFloor, AnalyticShapesKnowNoBound)
{
    const SphereSdf s({0.f, 0.f, 0.f}, 0.3f);
    EXPECT_FALSE(s.wsBoxAbove(boxAt({2.f, 0.f, 0.f}, 0.1f), 0.f));
}
