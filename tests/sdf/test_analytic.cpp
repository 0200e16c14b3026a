#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/util/errors.h>

#include "util/random_points.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

using namespace sdfcloth;
using sdfcloth::test::randomPoints;

namespace {

/// Central-difference gradient check plus |grad| = 1, away from kinks (where the difference
/// stencil straddles a medial surface the check is skipped: |fd| < 0.99).
void checkGradients(const Sdf& sdf, float extent)
{
    const float e = 1e-3f;
    std::size_t checked = 0;
    for (const Vec3f& p : randomPoints(4000, extent, 7)) {
        Vec3f g;
        const float v = sdf.wsValueAndGradient(p, &g);
        EXPECT_FLOAT_EQ(v, sdf.wsValue(p));
        EXPECT_NEAR(length(g), 1.f, 1e-5f) << sdf.describe();
        const Vec3f fd{(sdf.wsValue(p + Vec3f{e, 0, 0}) - sdf.wsValue(p - Vec3f{e, 0, 0})) / (2 * e),
                       (sdf.wsValue(p + Vec3f{0, e, 0}) - sdf.wsValue(p - Vec3f{0, e, 0})) / (2 * e),
                       (sdf.wsValue(p + Vec3f{0, 0, e}) - sdf.wsValue(p - Vec3f{0, 0, e})) / (2 * e)};
        if (length(fd) < 0.99f) continue;
        ++checked;
        EXPECT_NEAR(dot(g, normalizedOrZero(fd)), 1.f, 2e-3f) << sdf.describe() << " at " << p.x << "," << p.y << "," << p.z;
    }
    EXPECT_GT(checked, 3000u) << sdf.describe();
}

} // namespace

TEST(AnalyticSdf, PlaneIsSignedHeight)
{
    const PlaneSdf plane({0, 2, 0}, 0.5f);
    EXPECT_FLOAT_EQ(plane.wsValue({3, 1, -2}), 0.5f);
    EXPECT_FLOAT_EQ(plane.wsValue({0, 0, 0}), -0.5f);
    checkGradients(plane, 2.f);
    EXPECT_THROW(PlaneSdf({0, 0, 0}, 0.f), ValueError);
}

TEST(AnalyticSdf, SphereDistanceAndCentre)
{
    const SphereSdf s({1, 0, 0}, 0.5f);
    EXPECT_FLOAT_EQ(s.wsValue({1, 0, 0}), -0.5f);
    EXPECT_FLOAT_EQ(s.wsValue({3, 0, 0}), 1.5f);
    Vec3f g;
    s.wsValueAndGradient({1, 0, 0}, &g);
    EXPECT_EQ(g, Vec3f(0, 1, 0)); // documented choice at the centre, not NaN
    checkGradients(s, 2.f);
    EXPECT_THROW(SphereSdf({0, 0, 0}, -1.f), ValueError);
}

TEST(AnalyticSdf, BoxExactInsideOutsideAndRounded)
{
    const BoxSdf box({0, 0, 0}, {1, 2, 3});
    EXPECT_FLOAT_EQ(box.wsValue({0, 0, 0}), -1.f);     // nearest face x
    EXPECT_FLOAT_EQ(box.wsValue({2, 0, 0}), 1.f);      // face
    EXPECT_FLOAT_EQ(box.wsValue({2, 3, 0}), std::sqrt(2.f)); // edge
    EXPECT_FLOAT_EQ(box.wsValue({2, 3, 4}), std::sqrt(3.f)); // corner
    checkGradients(box, 4.f);
    const BoxSdf rounded({0, 0, 0}, {1, 1, 1}, 0.25f);
    EXPECT_FLOAT_EQ(rounded.wsValue({1, 0, 0}), 0.f);
    // The corner is a sphere of radius 0.25 around (0.75, 0.75, 0.75).
    const Vec3f c{0.75f, 0.75f, 0.75f};
    EXPECT_NEAR(rounded.wsValue(c + Vec3f{1, 1, 1}), std::sqrt(3.f) - 0.25f, 1e-6f);
    checkGradients(rounded, 2.f);
    EXPECT_THROW(BoxSdf({0, 0, 0}, {1, 1, 1}, 2.f), ValueError);
}

TEST(AnalyticSdf, CapsuleAndTorus)
{
    const CapsuleSdf cap({0, 0, 0}, {0, 1, 0}, 0.25f);
    EXPECT_FLOAT_EQ(cap.wsValue({1, 0.5f, 0}), 0.75f);
    EXPECT_FLOAT_EQ(cap.wsValue({0, 2, 0}), 0.75f);
    Vec3f g;
    EXPECT_FLOAT_EQ(cap.wsValueAndGradient({0, 0.5f, 0}, &g), -0.25f);
    EXPECT_NEAR(length(g), 1.f, 1e-6f);
    EXPECT_NEAR(dot(g, Vec3f(0, 1, 0)), 0.f, 1e-6f); // perpendicular to the axis
    checkGradients(cap, 2.f);

    const TorusSdf torus({0, 0, 0}, 1.f, 0.25f);
    EXPECT_FLOAT_EQ(torus.wsValue({1, 0, 0}), -0.25f);
    EXPECT_FLOAT_EQ(torus.wsValue({0, 0, 0}), 0.75f);
    EXPECT_FLOAT_EQ(torus.wsValue({0, 0, 2}), 0.75f);
    torus.wsValueAndGradient({0, 0, 0}, &g);
    EXPECT_NEAR(length(g), 1.f, 1e-6f);
    checkGradients(torus, 2.f);
}

TEST(AnalyticSdf, ConeIsExactAtTheTipTheSideAndTheBase)
{
    // Base radius 1 at y = 0, apex at y = 1: the slant makes 45 degrees.
    const ConeSdf cone({0, 0, 0}, {0, 1, 0}, 1.f);
    EXPECT_NEAR(cone.wsValue({0, 2, 0}), 1.f, 1e-6f);            // above the tip
    EXPECT_NEAR(cone.wsValue({0, -0.5f, 0}), 0.5f, 1e-6f);       // below the base
    EXPECT_NEAR(cone.wsValue({0, 0.25f, 0}), -0.25f, 1e-6f);     // inside, nearest the base
    EXPECT_NEAR(cone.wsValue({1, 1, 0}), std::sqrt(0.5f), 1e-6f); // off the slant's middle
    EXPECT_NEAR(cone.wsValue({0, 0.9f, 0}), -0.1f / std::sqrt(2.f), 1e-6f); // inside, under the tip
    Vec3f g;
    cone.wsValueAndGradient({0.5f + 0.3f, 0.5f + 0.3f, 0}, &g); // off the slant, along its normal
    EXPECT_NEAR(g.x, std::sqrt(0.5f), 1e-5f);
    EXPECT_NEAR(g.y, std::sqrt(0.5f), 1e-5f);
    cone.wsValueAndGradient({0, 0.5f, 0}, &g); // on the axis
    EXPECT_NEAR(length(g), 1.f, 1e-5f);
    checkGradients(cone, 2.f);
    // A tilted cone is the same shape moved.
    const ConeSdf tilted({1, 1, 1}, {1, 1, 2}, 1.f);
    EXPECT_NEAR(tilted.wsValue({1, 1, 3}), 1.f, 1e-6f);
    EXPECT_NEAR(tilted.wsValue({1, 1.5f, 1.1f}), -0.1f, 1e-6f);
    EXPECT_THROW(ConeSdf({0, 0, 0}, {0, 0, 0}, 1.f), ValueError);
}

TEST(AnalyticSdf, BatchedEqualsSingle)
{
    const std::vector<std::unique_ptr<Sdf>> shapes = [] {
        std::vector<std::unique_ptr<Sdf>> v;
        v.push_back(std::make_unique<SphereSdf>(Vec3f{0, 0, 0}, 1.f));
        v.push_back(std::make_unique<BoxSdf>(Vec3f{0, 0, 0}, Vec3f{1, 1, 1}, 0.1f));
        v.push_back(std::make_unique<TorusSdf>(Vec3f{0, 0, 0}, 1.f, 0.3f));
        v.push_back(std::make_unique<ConeSdf>(Vec3f{0, -1, 0}, Vec3f{0.2f, 1, 0}, 0.8f));
        return v;
    }();
    const auto pts = randomPoints(10000, 2.f, 3);
    for (const auto& s : shapes) {
        std::vector<float> phi(pts.size());
        std::vector<Vec3f> grad(pts.size());
        s->wsSample(pts.data(), pts.size(), phi.data(), grad.data());
        for (std::size_t i = 0; i < pts.size(); i += 97) {
            Vec3f g;
            EXPECT_EQ(phi[i], s->wsValueAndGradient(pts[i], &g));
            EXPECT_EQ(grad[i], g);
        }
    }
}
