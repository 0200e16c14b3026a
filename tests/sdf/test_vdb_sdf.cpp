#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <iostream>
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
    // Far field off: points 4 voxels in read past the 3-voxel band, which OpenVDB's sampler
    // reads as saturated (the far field is tested below).
    const VdbSdf nano(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb, false});
    const VdbSdf open(grid, {SdfInterpolation::Trilinear, VdbReadPath::OpenVdb, false});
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
          for (const bool far : {false, true}) {
            const VdbSdf sdf(grid, {interp, path, far});
            const float bg = sdf.background();
            EXPECT_FLOAT_EQ(bg, 3 * kVoxel);
            // No value exceeds the ceiling: the background, padded for the kernels' round-off.
            const float ceiling = sdf.valueCeiling();
            EXPECT_GE(ceiling, bg);
            EXPECT_LE(ceiling, bg + 1e-4f * (bg + kVoxel));
            Vec3f g{1, 1, 1};
            if (!far) {
                // Without a far field deep inside is as flat as outside: what the far field fixes.
                EXPECT_EQ(sdf.wsValueAndGradient({0.1f, -0.2f, 0.05f}, &g), -bg);
                EXPECT_EQ(g, Vec3f(0, 0, 0));
            }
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
                EXPECT_LE(v, ceiling);
                EXPECT_LE(length(g), 1.05f);
            }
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

TEST(VdbSdf, VoxelsThatAreNotCubesAreRefusedNamingTheirSizes)
{
    // A level set's values are distances whichever way they are read, and its band is so many
    // voxels: stretched voxels make neither true. A rotated grid with cubic voxels is fine
    // (AffineTransformsAreHonoured); one stretched along y, or sheared, is not.
    auto stretched = sphereGrid()->deepCopy();
    auto xf = openvdb::math::Transform::createLinearTransform(kVoxel);
    xf->postScale(openvdb::Vec3d(1.0, 2.0, 1.0));
    stretched->setTransform(xf);
    stretched->setName("stretched");
    try {
        const VdbSdf sdf(stretched);
        ADD_FAILURE() << "a grid of 1 x 2 x 1 voxels was taken";
    } catch (const ValueError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("grid 'stretched' has voxels of"), std::string::npos) << m;
        EXPECT_NE(m.find("not cubic"), std::string::npos) << m;
    }
    auto sheared = sphereGrid()->deepCopy();
    openvdb::math::Mat4d shear = openvdb::math::Mat4d::identity();
    shear.setToScale(openvdb::Vec3d(kVoxel));
    shear(1, 0) = 0.5 * kVoxel;
    sheared->setTransform(openvdb::math::Transform::createLinearTransform(shear));
    EXPECT_THROW(VdbSdf{sheared}, ValueError);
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

// ---- the far field (recovery from deeper inside than the band) -------------------------------

namespace {

const Vec3f kC{0.1f, -0.2f, 0.05f};
constexpr float kPi = 3.14159265f;

/// An analytic solid sampled into a 3 + 3 voxel band at kVoxel (exact distances at voxel centres).
openvdb::FloatGrid::Ptr sampled(const Sdf& exact)
{
    initializeOpenVdb();
    return sampleSdfLevelSet(exact, exact.wsBounds(), kVoxel, 3 * kVoxel, 3 * kVoxel);
}

float angleDeg(const Vec3f& a, const Vec3f& b)
{
    const float c = dot(normalizedOrZero(a), normalizedOrZero(b));
    return std::acos(std::clamp(c, -1.f, 1.f)) * 180.f / kPi;
}

constexpr SdfInterpolation kInterps[] = {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline};
constexpr VdbReadPath kPaths[] = {VdbReadPath::NanoVdb, VdbReadPath::OpenVdb};

} // namespace

TEST(VdbSdf, FarFieldGivesDistanceAndOutwardDirectionDeepInside)
{
    // Deep: farther in than the band (3 voxels) plus half a voxel, so the fine field alone is
    // flat there or fading. Where the exact gradient is well defined over a coarse stencil
    // (3 coarse voxels or more from the sphere's centre; on the box, the nearest face nearer than the next by
    // two coarse voxels) the far field's direction is within 15 degrees of it and its value
    // within one coarse voxel of the exact distance.
    const SphereSdf sphere(kC, 1.f);
    const BoxSdf box(kC, {0.8f, 0.6f, 0.5f});
    const Sdf* shapes[] = {&sphere, &box};
    for (const Sdf* exact : shapes) {
        const auto grid = sampled(*exact);
        for (const auto path : kPaths) {
            for (const auto interp : kInterps) {
                const VdbSdf sdf(grid, {interp, path});
                const VdbFarFieldInfo far = sdf.prepareFarField();
                ASSERT_TRUE(far.built) << far.note;
                EXPECT_EQ(far.factor, 4);
                EXPECT_LT(far.slope, 1.1f); // exact distances: little above sqrt(3) (coarse interpolation error)
                EXPECT_NE(sdf.describe().find("far field voxel 0.2"), std::string::npos) << sdf.describe();
                const float H = float(far.voxelSize), band = 3 * kVoxel;
                std::mt19937 rng(11);
                const BBox3f b = exact->wsBounds();
                std::uniform_real_distribution<float> ux(b.min.x, b.max.x), uy(b.min.y, b.max.y), uz(b.min.z, b.max.z);
                std::size_t n = 0;
                float maxErr = 0.f, maxAngle = 0.f, maxGrad = 0.f;
                while (n < 3000) {
                    const Vec3f p{ux(rng), uy(rng), uz(rng)};
                    Vec3f ge;
                    const float e = exact->wsValueAndGradient(p, &ge);
                    if (!(e < -band - 0.5f * kVoxel)) continue;
                    if (exact == &sphere && length(p - kC) < 3 * H) continue;
                    if (exact == &box) {
                        const Vec3f q = p - kC;
                        float d[3] = {0.8f - std::fabs(q.x), 0.6f - std::fabs(q.y), 0.5f - std::fabs(q.z)};
                        std::sort(d, d + 3);
                        if (d[1] - d[0] < 2 * H) continue;
                    }
                    ++n;
                    Vec3f g;
                    const float v = sdf.wsValueAndGradient(p, &g);
                    maxErr = std::max(maxErr, std::fabs(v - e));
                    maxAngle = std::max(maxAngle, angleDeg(g, ge));
                    maxGrad = std::max(maxGrad, length(g));
                    // Deep inside the far field's measured slope enters the bound.
                    ASSERT_LE(length(g), sdf.gradientBound() * far.slope);
                }
                EXPECT_LE(maxErr, H);
                EXPECT_LE(maxAngle, 15.f); // measured 12.2 (trilinear), 9.4 (B-spline)
                std::cout << (exact == &sphere ? "sphere" : "box") << " " << (path == VdbReadPath::NanoVdb ? "nanovdb" : "openvdb")
                          << " " << (interp == SdfInterpolation::Trilinear ? "trilinear" : "triquadratic")
                          << ": far field max |phi - exact| " << maxErr / H << " coarse voxels, max angle " << maxAngle
                          << " deg, max |grad| " << maxGrad << "\n";
            }
        }
        // Both read paths: the same values, the same arithmetic, bitwise the same results.
        const VdbSdf nano(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
        const VdbSdf open(grid, {SdfInterpolation::Trilinear, VdbReadPath::OpenVdb});
        for (float t = -0.7f; t < 0.7f; t += 0.013f) {
            Vec3f gn, go;
            const Vec3f p = kC + Vec3f{t, 0.37f * t, -0.21f * t};
            ASSERT_EQ(nano.wsValueAndGradient(p, &gn), open.wsValueAndGradient(p, &go));
            ASSERT_EQ(gn, go);
        }
    }
}

TEST(VdbSdf, FarFieldTransitionIsContinuousMonotoneAndOutward)
{
    // Along rays from deep inside out through the band: phi never decreases toward the surface,
    // never jumps (steps bounded by gradientBound() * farField().slope times the step), the
    // gradient points out with |grad| <= that bound; near the surface the field is bitwise the one without a
    // far field (no saturated voxel is read there).
    const SphereSdf sphere(kC, 1.f);
    const auto grid = sampled(sphere);
    std::mt19937 rng(12);
    std::normal_distribution<float> nd;
    for (const auto path : kPaths) {
        for (const auto interp : kInterps) {
            const VdbSdf sdf(grid, {interp, path});
            const VdbSdf off(grid, {interp, path, false});
            const VdbFarFieldInfo far = sdf.prepareFarField();
            ASSERT_TRUE(far.built);
            const float bound = sdf.gradientBound() * far.slope;
            const float step = kVoxel / 20.f;
            std::size_t same = 0, stuckOff = 0, deep = 0;
            for (int ray = 0; ray < 100; ++ray) {
                const Vec3f dir = normalizedOrZero(Vec3f{nd(rng), nd(rng), nd(rng)});
                float prev = -INFINITY;
                for (float r = 0.45f; r < 1.f + 2 * kVoxel; r += step) {
                    const Vec3f p = kC + dir * r;
                    Vec3f g, go;
                    const float v = sdf.wsValueAndGradient(p, &g);
                    const float vo = off.wsValueAndGradient(p, &go);
                    ASSERT_TRUE(std::isfinite(v) && isFinite(g));
                    if (prev > -INFINITY) {
                        ASSERT_GE(v, prev - 1e-6f) << "r " << r; // monotone toward the surface
                        ASSERT_LE(v - prev, bound * step * 1.01f + 1e-6f) << "r " << r; // continuous
                    }
                    prev = v;
                    ASSERT_GT(dot(g, dir), 0.f) << "r " << r;
                    ASSERT_LE(length(g), bound * (1.f + 1e-5f)) << "r " << r;
                    if (std::fabs(r - 1.f) <= 0.3f * kVoxel) {
                        ASSERT_EQ(v, vo);
                        ASSERT_EQ(g, go);
                        ++same;
                    }
                    if (r < 1.f - 3 * kVoxel - 2 * kVoxel) {
                        ++deep;
                        // What the far field fixes: flat, no direction (zero for trilinear;
                        // the B-spline's weights leave round-off, ~1e-6 here).
                        stuckOff += std::fabs(vo + sdf.background()) <= 1e-6f && length(go) <= 1e-4f;
                    }
                }
            }
            EXPECT_GT(same, 1000u);
            EXPECT_EQ(stuckOff, deep) << int(path) << " " << int(interp);
        }
    }
}

TEST(VdbSdf, FarFieldFallsBackWithoutAClosedInterior)
{
    initializeOpenVdb();
    const auto check = [](openvdb::FloatGrid::Ptr grid, const std::string& why) {
        for (const auto path : kPaths) {
            const VdbSdf sdf(grid, {SdfInterpolation::Trilinear, path});
            EXPECT_FALSE(sdf.farField().built) << why;
            EXPECT_NE(sdf.farField().note.find(why), std::string::npos) << sdf.farField().note;
            EXPECT_NE(sdf.describe().find("no far field (" + sdf.farField().note + ")"), std::string::npos)
                << sdf.describe();
            EXPECT_FLOAT_EQ(sdf.gradientBound(), std::sqrt(3.f));
            Vec3f g;
            for (const Vec3f& p : {Vec3f{0, 0, 0}, kC, Vec3f{0.3f, -0.4f, 0.1f}})
                EXPECT_TRUE(std::isfinite(sdf.wsValueAndGradient(p, &g)) && isFinite(g));
        }
    };
    auto empty = openvdb::FloatGrid::create(3 * kVoxel);
    empty->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
    check(empty, "empty grid");
    // A sphere cut by the sampled box: its band and interior run into the grid's edge.
    const SphereSdf sphere(kC, 1.f);
    check(sampleSdfLevelSet(sphere, BBox3f{kC - Vec3f{1.2f, 1.2f, 0.4f}, kC + Vec3f{1.2f, 1.2f, 0.4f}}, kVoxel,
                            3 * kVoxel, 3 * kVoxel),
          "not closed");
    // An open surface: the plane's solid side reaches every edge of the band.
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.f);
    check(sampleSdfLevelSet(plane, BBox3f{Vec3f{-0.5f, -0.5f, -0.5f}, Vec3f{0.5f, 0.5f, 0.5f}}, kVoxel, 3 * kVoxel,
                            3 * kVoxel),
          "not closed");
    // No interior at all (an unsigned field).
    auto unsignedGrid = sphereGrid()->deepCopy();
    for (auto it = unsignedGrid->beginValueAll(); it; ++it) it.setValue(std::fabs(*it));
    check(unsignedGrid, "no interior");
    // A thin solid: nothing deeper than the band, nothing to fill.
    check(sampled(BoxSdf(kC, {0.5f, 0.5f, 2.5f * kVoxel})), "nothing saturates");
    // And off when asked.
    const VdbSdf off(sphereGrid(), {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb, false});
    EXPECT_EQ(off.farField().note, "off");
    const VdbSdf on(sphereGrid(), {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb, true});
    ASSERT_TRUE(on.prepareFarField().built);
    EXPECT_EQ(on.queryMemoryBytes(), off.queryMemoryBytes() + on.farField().memoryBytes);
}

TEST(VdbSdf, FarFieldIsBitwiseTheSameAtAnyThreadCount)
{
    // Built and queried at 1, 2 and 8 threads: the same coarse grid, the same answers.
    const BoxSdf box(kC, {0.8f, 0.6f, 0.5f});
    const auto grid = sampled(box);
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(-0.9f, 0.9f);
    std::vector<Vec3f> pts(60000);
    for (auto& p : pts) p = kC + Vec3f{u(rng), 0.75f * u(rng), 0.6f * u(rng)};
    for (const auto interp : kInterps) {
        std::vector<float> phi1;
        std::vector<Vec3f> g1;
        VdbFarFieldInfo info1;
        for (const int threads : {1, 2, 8}) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
            tbb::task_arena arena(threads);
            std::vector<float> phi(pts.size());
            std::vector<Vec3f> g(pts.size());
            VdbFarFieldInfo info;
            arena.execute([&] {
                const VdbSdf sdf(grid, {interp, VdbReadPath::NanoVdb});
                sdf.wsSample(pts.data(), pts.size(), phi.data(), g.data());
                info = sdf.farField();
            });
            ASSERT_TRUE(info.built);
            if (threads == 1) {
                phi1 = phi, g1 = g, info1 = info;
                continue;
            }
            EXPECT_EQ(info.activeVoxels, info1.activeVoxels);
            EXPECT_EQ(info.slope, info1.slope);
            for (std::size_t i = 0; i < pts.size(); ++i) {
                ASSERT_EQ(phi[i], phi1[i]) << threads << " threads, point " << i;
                ASSERT_EQ(g[i], g1[i]);
            }
        }
    }
}

TEST(VdbSdf, FarFieldIsBuiltOnlyByTheFirstQueryDeeperThanTheBand)
{
    // Lazy (a scene pays only for what it uses): queries outside and through the band
    // never build it; the first one that reads a saturated-inside value does, and from then on
    // every answer is bitwise the one of a far field built up front (prepareFarField()), deep
    // and shallow alike. Off: never built, however deep the query.
    const SphereSdf sphere(kC, 1.f);
    const auto grid = sampled(sphere);
    std::mt19937 rng(14);
    std::normal_distribution<float> nd;
    std::uniform_real_distribution<float> ur(0.f, 1.f);
    std::vector<Vec3f> shallow, deep;
    for (int n = 0; n < 4000; ++n) {
        const Vec3f dir = normalizedOrZero(Vec3f{nd(rng), nd(rng), nd(rng)});
        // The band is 3 voxels each side; the B-spline reads voxels up to 1.5 voxels away per
        // axis (2.6 diagonally): points up to 0.25 voxels inside read no saturated value.
        shallow.push_back(kC + dir * (1.f - 0.25f * kVoxel + 3.f * kVoxel * ur(rng)));
        deep.push_back(kC + dir * (0.9f * ur(rng)));
    }
    for (const auto path : kPaths) {
        for (const auto interp : kInterps) {
            const VdbSdf lazy(grid, {interp, path});
            const VdbSdf eager(grid, {interp, path});
            ASSERT_TRUE(eager.prepareFarField().built);
            ASSERT_FALSE(lazy.farFieldBuilt());
            EXPECT_NE(lazy.describe().find("not built yet"), std::string::npos) << lazy.describe();
            EXPECT_EQ(lazy.queryMemoryBytes() + eager.farField().memoryBytes, eager.queryMemoryBytes());
            std::vector<float> pl(shallow.size()), pe(shallow.size());
            std::vector<Vec3f> gl(shallow.size()), ge(shallow.size());
            lazy.wsSample(shallow.data(), shallow.size(), pl.data(), gl.data());
            for (const Vec3f& p : shallow) lazy.wsValue(p);
            ASSERT_FALSE(lazy.farFieldBuilt()) << "a query within the band built the far field";
            EXPECT_FALSE(lazy.farField().attempted);
            eager.wsSample(shallow.data(), shallow.size(), pe.data(), ge.data());
            for (std::size_t i = 0; i < shallow.size(); ++i) {
                ASSERT_EQ(pl[i], pe[i]);
                ASSERT_EQ(gl[i], ge[i]);
            }
            // One deep single query builds it, and answers as the eager one does.
            Vec3f g1, g2;
            ASSERT_EQ(lazy.wsValueAndGradient(kC + Vec3f{0.1f, 0.2f, -0.3f}, &g1),
                      eager.wsValueAndGradient(kC + Vec3f{0.1f, 0.2f, -0.3f}, &g2));
            ASSERT_EQ(g1, g2);
            ASSERT_TRUE(lazy.farFieldBuilt());
            const VdbFarFieldInfo li = lazy.farField(), ei = eager.farField();
            EXPECT_TRUE(li.attempted);
            EXPECT_GT(li.buildMs, 0.0);
            EXPECT_EQ(li.activeVoxels, ei.activeVoxels);
            EXPECT_EQ(li.slope, ei.slope);
            EXPECT_EQ(li.memoryBytes, ei.memoryBytes);
            EXPECT_NE(lazy.describe().find("built in"), std::string::npos) << lazy.describe();
            pl.resize(deep.size()), pe.resize(deep.size()), gl.resize(deep.size()), ge.resize(deep.size());
            lazy.wsSample(deep.data(), deep.size(), pl.data(), gl.data());
            eager.wsSample(deep.data(), deep.size(), pe.data(), ge.data());
            std::size_t moved = 0;
            for (std::size_t i = 0; i < deep.size(); ++i) {
                ASSERT_EQ(pl[i], pe[i]);
                ASSERT_EQ(gl[i], ge[i]);
                moved += pl[i] < -lazy.background() - kVoxel; // deeper than the band could say
            }
            EXPECT_GT(moved, deep.size() / 2);
        }
    }
    // A first deep query in a parallel batch: every block races to the build; one runs it,
    // the others join or wait, and the answers are the eager ones.
    const VdbSdf racing(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
    const VdbSdf eager(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb});
    eager.prepareFarField();
    std::vector<Vec3f> many;
    for (int rep = 0; rep < 16; ++rep) many.insert(many.end(), deep.begin(), deep.end());
    std::vector<float> pr(many.size()), pe(many.size());
    racing.wsSample(many.data(), many.size(), pr.data(), nullptr);
    eager.wsSample(many.data(), many.size(), pe.data(), nullptr);
    ASSERT_TRUE(racing.farFieldBuilt());
    for (std::size_t i = 0; i < many.size(); ++i) ASSERT_EQ(pr[i], pe[i]);
    // Off: never built.
    const VdbSdf off(grid, {SdfInterpolation::Trilinear, VdbReadPath::NanoVdb, false});
    off.wsSample(deep.data(), deep.size(), pr.data(), nullptr);
    EXPECT_FALSE(off.farFieldBuilt());
    EXPECT_FALSE(off.prepareFarField().attempted);
    EXPECT_EQ(off.farField().note, "off");
}

TEST(VdbSdf, ReaderGivesTheSdfsOwnBitsOnEveryPathAndItsFarField)
{
    // A reader keeps its accessor and last leaf between queries: whatever order the queries
    // come in (a coherent walk that stays in one leaf, random jumps across the grid, deep points
    // that build the far field mid-run, points off the grid), every answer is the Sdf's own.
    const BoxSdf box(kC, {0.8f, 0.6f, 0.5f});
    const auto grid = sampled(box);
    std::mt19937 rng(15);
    std::uniform_real_distribution<float> u(-1.2f, 1.2f);
    std::vector<Vec3f> pts;
    // Runs of a coherent walk (steps of 0.1 voxel: mostly the last query's leaf), then random
    // jumps (deep ones too), then a point off the grid, repeated.
    Vec3f walk = kC + Vec3f{0.79f, 0.1f, 0.f};
    for (int run = 0; run < 6; ++run) {
        for (int n = 0; n < 500; ++n) {
            walk += Vec3f{u(rng), u(rng), u(rng)} * (0.1f * kVoxel);
            pts.push_back(walk);
        }
        for (int n = 0; n < 500; ++n) pts.push_back(kC + Vec3f{u(rng), u(rng), u(rng)});
        pts.push_back(kC + Vec3f{40.f, -3.f, u(rng)});
    }
    for (const auto path : kPaths) {
        for (const auto interp : kInterps) {
            for (const bool farField : {true, false}) {
                VdbSdfSettings s{interp, path};
                s.farField = farField;
                const VdbSdf sdf(grid, s), eager(grid, s);
                eager.prepareFarField();
                const std::unique_ptr<SdfReader> rd = sdf.reader(); // made before the far field is
                const std::unique_ptr<SdfReader> after = eager.reader(); // and after
                ASSERT_TRUE(rd && after);
                for (const Vec3f& p : pts) {
                    Vec3f gr, gs;
                    const float vr = rd->wsValueAndGradient(p, &gr);
                    ASSERT_EQ(vr, sdf.wsValueAndGradient(p, &gs)) << int(interp) << " at " << p.x;
                    ASSERT_EQ(gr, gs);
                    ASSERT_EQ(rd->wsValue(p), sdf.wsValue(p));
                    Vec3f ga;
                    ASSERT_EQ(after->wsValueAndGradient(p, &ga), vr);
                    ASSERT_EQ(ga, gr);
                }
                EXPECT_EQ(sdf.farFieldBuilt(), farField) << "deep points were queried";
            }
        }
    }
}

TEST(VdbSdf, ABandNarrowerThanTheContactShellIsWidenedToItAndKeepsItsInside)
{
    // A sphere (r 1) with a 2-voxel band, asked to hold distances out to 4.2 voxels: widened
    // by whole voxels to at least 4.7 voxels, where the value is the distance to the sphere
    // within a tenth of a voxel, with a gradient; inside, every query reads as before.
    const auto grid = sphereGrid(1.f, 2.f);
    const Vec3f c{0.1f, -0.2f, 0.05f};
    VdbSdfSettings s;
    s.interpolation = SdfInterpolation::TriquadraticBSpline;
    s.minExteriorBandM = 4.2 * kVoxel;
    const VdbSdf narrow(grid, {s.interpolation}), wide(grid, s);
    EXPECT_FLOAT_EQ(wide.bakedBackground(), 2 * kVoxel);
    EXPECT_GE(wide.background(), 4.7f * kVoxel);
    EXPECT_LE(wide.background(), 5.01f * kVoxel);
    EXPECT_NE(wide.describe().find("widened"), std::string::npos);
    EXPECT_EQ(narrow.background(), narrow.bakedBackground());
    std::mt19937 rng(5);
    std::normal_distribution<float> g;
    for (int i = 0; i < 500; ++i) {
        const Vec3f dir = normalizedOrZero(Vec3f{g(rng), g(rng), g(rng)});
        // Out to the shell: a distance with a gradient.
        const float d = (1.f + 4.2f * kVoxel * float(i % 50) / 49.f);
        Vec3f grad;
        const float phi = wide.wsValueAndGradient(c + dir * d, &grad);
        EXPECT_NEAR(phi, d - 1.f, 0.1f * kVoxel) << i;
        // |grad| 1 where the B-spline's stencil (1.5 voxels) stays in the band; at the shell
        // it reads a saturated voxel or two and starts to fade.
        if (d - 1.f <= 3.4f * kVoxel) EXPECT_NEAR(length(grad), 1.f, 0.05f) << i;
        else EXPECT_GT(length(grad), 0.85f) << i;
        // Inside the sphere past the band's first voxel, the same bits as the grid as given.
        const Vec3f in = c + dir * (1.f - 2.5f * kVoxel * float(i % 7) / 6.f - 1.5f * kVoxel);
        Vec3f g0, g1;
        EXPECT_EQ(wide.wsValueAndGradient(in, &g1), narrow.wsValueAndGradient(in, &g0)) << i;
        EXPECT_EQ(g1, g0);
    }
    // A grid already wide enough is left as it is, bit for bit.
    const VdbSdf enough(grid, {s.interpolation, VdbReadPath::NanoVdb, true, std::size_t(1) << 21, 1.4 * kVoxel});
    EXPECT_EQ(enough.background(), 2 * kVoxel);
    EXPECT_EQ(&enough.grid(), grid.get());
}

TEST(VdbSdf, AWidenedBandIsBitwiseTheSameAtAnyThreadCount)
{
    const auto grid = sphereGrid(1.f, 2.f);
    VdbSdfSettings s;
    s.minExteriorBandM = 6 * kVoxel;
    std::vector<Vec3f> pts = shellPoints(20000, 1.f, 6 * kVoxel, 3);
    for (auto& p : pts) p += Vec3f{0.1f, -0.2f, 0.05f};
    std::vector<float> phi1;
    for (const int threads : {1, 2, 8}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        tbb::task_arena arena(threads);
        std::vector<float> phi(pts.size());
        arena.execute([&] {
            const VdbSdf sdf(grid, s);
            sdf.wsSample(pts.data(), pts.size(), phi.data(), nullptr);
        });
        if (threads == 1) {
            phi1 = phi;
            continue;
        }
        for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(phi[i], phi1[i]) << threads << " threads, point " << i;
    }
}
