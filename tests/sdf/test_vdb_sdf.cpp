#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <vector>

using namespace sdfcloth;

namespace {

constexpr float kVoxel = 0.05f;

openvdb::FloatGrid::Ptr sphereGrid(float radius = 1.f, float halfWidth = 3.f)
{
    initializeOpenVdb();
    return openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0.1f, -0.2f, 0.05f),
                                                                    kVoxel, halfWidth);
}

/// Points within `shell` of the sphere surface (the band), deterministic.
std::vector<Vec3f> shellPoints(std::size_t n, float radius, float shell, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g;
    std::uniform_real_distribution<float> u(-shell, shell);
    std::vector<Vec3f> p(n);
    for (auto& x : p) {
        const Vec3f d = normalizedOrZero(Vec3f{g(rng), g(rng), g(rng)});
        x = Vec3f{0.1f, -0.2f, 0.05f} + d * (radius + u(rng));
    }
    return p;
}

} // namespace

TEST(VdbSdf, TrilinearMatchesOpenVdbBoxSamplerOnBothReadPaths)
{
    const auto grid = sphereGrid();
    const VdbSdf nano(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
    const VdbSdf open(grid, {SdfInterpolation::Trilinear, VdbReadPath::OpenVdb});
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> ref(*grid);
    for (const Vec3f& p : shellPoints(20000, 1.f, 4 * kVoxel, 1)) {
        const float r = ref.wsSample(openvdb::Vec3d(p.x, p.y, p.z));
        Vec3f gn, go;
        const float vn = nano.wsValueAndGradient(p, &gn);
        const float vo = open.wsValueAndGradient(p, &go);
        ASSERT_NEAR(vn, r, 1e-6f);
        ASSERT_EQ(vn, vo); // same values, same arithmetic: bitwise equal
        ASSERT_EQ(gn, go);
    }
}

TEST(VdbSdf, GradientIsTheGradientOfTheInterpolant)
{
    const auto grid = sphereGrid();
    for (const auto interp : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
        const VdbSdf sdf(grid, {interp, VdbReadPath::NanoVdb});
        const float e = 1e-3f * kVoxel;
        std::size_t checked = 0;
        for (const Vec3f& p : shellPoints(5000, 1.f, 2 * kVoxel, 2)) {
            // Keep the finite-difference stencil inside one cell (trilinear kinks at faces).
            const auto safe = [&](float c, float origin) {
                const float f = (c - origin) / kVoxel;
                const float t = f - (interp == SdfInterpolation::Trilinear ? std::floor(f) : std::nearbyint(f) - 0.5f);
                return t > 0.01f && t < 0.99f;
            };
            if (!safe(p.x, 0.f) || !safe(p.y, 0.f) || !safe(p.z, 0.f)) continue;
            Vec3f g;
            sdf.wsValueAndGradient(p, &g);
            const Vec3f fd{(sdf.wsValue(p + Vec3f{e, 0, 0}) - sdf.wsValue(p - Vec3f{e, 0, 0})) / (2 * e),
                           (sdf.wsValue(p + Vec3f{0, e, 0}) - sdf.wsValue(p - Vec3f{0, e, 0})) / (2 * e),
                           (sdf.wsValue(p + Vec3f{0, 0, e}) - sdf.wsValue(p - Vec3f{0, 0, e})) / (2 * e)};
            ASSERT_NEAR(length(fd - g), 0.f, 2e-2f) << "interp " << int(interp);
            ++checked;
        }
        EXPECT_GT(checked, 3000u);
    }
}

TEST(VdbSdf, GradientMagnitudeIsOneInTheBand)
{
    const auto grid = sphereGrid();
    for (const auto interp : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
        const VdbSdf sdf(grid, {interp, VdbReadPath::NanoVdb});
        std::size_t good = 0, n = 0;
        for (const Vec3f& p : shellPoints(5000, 1.f, 1.5f * kVoxel, 3)) {
            Vec3f g;
            const float v = sdf.wsValueAndGradient(p, &g);
            const float exact = length(p - Vec3f{0.1f, -0.2f, 0.05f}) - 1.f;
            EXPECT_NEAR(v, exact, 0.05f * kVoxel);
            good += std::fabs(length(g) - 1.f) < 0.03f;
            ++n;
        }
        EXPECT_GE(double(good) / double(n), 0.99) << "interp " << int(interp);
    }
}

TEST(VdbSdf, TriquadraticReproducesLinearFieldsAndIsC1)
{
    initializeOpenVdb();
    // A linear field over a block of active voxels: both samplers must reproduce it exactly.
    auto grid = openvdb::FloatGrid::create(10.f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
    auto acc = grid->getAccessor();
    const openvdb::Vec3f a(0.3f, -0.2f, 0.5f);
    for (int i = -20; i <= 20; ++i)
        for (int j = -20; j <= 20; ++j)
            for (int k = -20; k <= 20; ++k) acc.setValue({i, j, k}, kVoxel * (a.x() * i + a.y() * j + a.z() * k) + 0.1f);
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-15 * kVoxel, 15 * kVoxel);
    for (const auto interp : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
        const VdbSdf sdf(grid, {interp, VdbReadPath::NanoVdb});
        for (int n = 0; n < 2000; ++n) {
            const Vec3f p{u(rng), u(rng), u(rng)};
            Vec3f g;
            const float v = sdf.wsValueAndGradient(p, &g);
            ASSERT_NEAR(v, a.x() * p.x + a.y() * p.y + a.z() * p.z + 0.1f, 2e-6f);
            ASSERT_NEAR(g.x, a.x(), 1e-4f);
            ASSERT_NEAR(g.y, a.y(), 1e-4f);
            ASSERT_NEAR(g.z, a.z(), 1e-4f);
        }
    }
    // C1: on the sphere, the B-spline gradient does not jump across the planes where its
    // stencil switches (half-integer index coordinates); trilinear's does across cell faces.
    const auto sphere = sphereGrid();
    const VdbSdf quad(sphere, {SdfInterpolation::TriquadraticBSpline, VdbReadPath::NanoVdb});
    const VdbSdf lin(sphere, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
    float maxJumpQuad = 0.f, maxJumpLin = 0.f;
    for (const Vec3f& p0 : shellPoints(2000, 1.f, kVoxel, 5)) {
        const float e = 1e-4f * kVoxel;
        Vec3f p = p0;
        p.x = (std::floor(p.x / kVoxel) + 0.5f) * kVoxel; // a B-spline switch plane
        Vec3f g0, g1;
        quad.wsValueAndGradient(p - Vec3f{e, 0, 0}, &g0);
        quad.wsValueAndGradient(p + Vec3f{e, 0, 0}, &g1);
        maxJumpQuad = std::max(maxJumpQuad, length(g1 - g0));
        p.x = std::floor(p0.x / kVoxel) * kVoxel; // a trilinear cell face
        lin.wsValueAndGradient(p - Vec3f{e, 0, 0}, &g0);
        lin.wsValueAndGradient(p + Vec3f{e, 0, 0}, &g1);
        maxJumpLin = std::max(maxJumpLin, length(g1 - g0));
    }
    EXPECT_LT(maxJumpQuad, 1e-2f);
    EXPECT_GT(maxJumpLin, 10 * maxJumpQuad); // the reason the B-spline option exists
}

TEST(VdbSdf, SaturatesOutsideTheBandWithZeroGradientAndNeverNaN)
{
    const auto grid = sphereGrid();
    for (const auto path : {VdbReadPath::NanoVdb, VdbReadPath::OpenVdb}) {
        for (const auto interp : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
            const VdbSdf sdf(grid, {interp, path});
            const float bg = sdf.background();
            EXPECT_FLOAT_EQ(bg, 3 * kVoxel);
            Vec3f g{1, 1, 1};
            EXPECT_EQ(sdf.wsValueAndGradient({0.1f, -0.2f, 0.05f}, &g), -bg); // deep inside
            EXPECT_EQ(g, Vec3f(0, 0, 0));
            g = {1, 1, 1};
            EXPECT_EQ(sdf.wsValueAndGradient({0.1f, 1.5f, 0.05f}, &g), bg); // outside the band
            EXPECT_EQ(g, Vec3f(0, 0, 0));
            g = {1, 1, 1};
            EXPECT_EQ(sdf.wsValueAndGradient({100.f, 0.f, 0.f}, &g), bg); // off the grid
            EXPECT_EQ(g, Vec3f(0, 0, 0));
            for (const Vec3f& p : {Vec3f{1e30f, -1e30f, 0.f}, Vec3f{NAN, 0.f, 0.f}, Vec3f{INFINITY, 0.f, 0.f}}) {
                const float v = sdf.wsValueAndGradient(p, &g);
                EXPECT_TRUE(std::isfinite(v));
                EXPECT_TRUE(isFinite(g));
            }
            // Across the band's edge the value is continuous and |grad| fades but stays finite.
            for (float r = 1.f; r < 1.3f; r += 0.001f) {
                const float v = sdf.wsValueAndGradient({0.1f + r, -0.2f + 0.013f, 0.05f + 0.007f}, &g);
                EXPECT_LE(v, bg * (1.f + 1e-6f)); // interpolating equal values may round by an ulp
                EXPECT_LE(length(g), 1.05f);
            }
        }
    }
}

TEST(VdbSdf, AffineTransformsAreHonoured)
{
    auto grid = sphereGrid()->deepCopy();
    // Rotate and translate the grid: a rigid motion keeps it a distance field.
    auto xf = openvdb::math::Transform::createLinearTransform(kVoxel);
    xf->postRotate(0.7, openvdb::math::Y_AXIS);
    xf->postRotate(0.3, openvdb::math::X_AXIS);
    xf->postTranslate(openvdb::Vec3d(0.5, 0.25, -1.0));
    grid->setTransform(xf);
    const VdbSdf sdf(grid);
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> ref(*grid);
    const openvdb::Vec3d c = xf->indexToWorld(openvdb::Vec3d(0.1, -0.2, 0.05) / kVoxel);
    const Vec3f centre(float(c.x()), float(c.y()), float(c.z()));
    std::size_t aligned = 0;
    const auto pts = shellPoints(5000, 1.f, kVoxel, 6);
    for (Vec3f p : pts) {
        p = p - Vec3f{0.1f, -0.2f, 0.05f} + centre;
        Vec3f g;
        const float v = sdf.wsValueAndGradient(p, &g);
        ASSERT_NEAR(v, ref.wsSample(openvdb::Vec3d(p.x, p.y, p.z)), 1e-5f);
        aligned += dot(normalizedOrZero(g), normalizedOrZero(p - centre)) > 0.995f;
    }
    EXPECT_GE(aligned, pts.size() * 99 / 100); // gradient rotated with the grid
}

TEST(VdbSdf, BatchedIsBitwiseTheSameAtAnyThreadCount)
{
    const auto grid = sphereGrid();
    const VdbSdf sdf(grid);
    const auto pts = shellPoints(100000, 1.f, 4 * kVoxel, 7);
    std::vector<float> phi1(pts.size()), phi2(pts.size());
    std::vector<Vec3f> g1(pts.size()), g2(pts.size());
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        sdf.wsSample(pts.data(), pts.size(), phi1.data(), g1.data());
    }
    sdf.wsSample(pts.data(), pts.size(), phi2.data(), g2.data());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        ASSERT_EQ(phi1[i], phi2[i]);
        ASSERT_EQ(g1[i], g2[i]);
    }
    for (std::size_t i = 0; i < pts.size(); i += 101) {
        Vec3f g;
        ASSERT_EQ(sdf.wsValueAndGradient(pts[i], &g), phi1[i]);
        ASSERT_EQ(g, g1[i]);
    }
    // Value-only and gradient-only batches agree with the full one.
    std::vector<float> phiOnly(pts.size());
    sdf.wsSample(pts.data(), pts.size(), phiOnly.data(), nullptr);
    EXPECT_EQ(phiOnly, phi1);
}

TEST(VdbSdf, RefusesNullAndNonFiniteGrids)
{
    EXPECT_THROW(VdbSdf(nullptr), ValueError);
    auto grid = sphereGrid()->deepCopy();
    grid->tree().setValue(openvdb::Coord(20, 0, 0), NAN);
    EXPECT_THROW(VdbSdf{grid}, ValueError);
}

TEST(VdbSdf, BoundsCoverTheBand)
{
    const VdbSdf sdf(sphereGrid());
    const BBox3f b = sdf.wsBounds();
    EXPECT_LE(b.min.x, 0.1f - 1.f - 2 * kVoxel);
    EXPECT_GE(b.max.y, -0.2f + 1.f + 2 * kVoxel);
    EXPECT_LE(b.max.z, 0.05f + 1.f + 5 * kVoxel);
}
