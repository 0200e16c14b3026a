// Contact responses (method.md sections 2-3): eq. 4's scales, eq. 5's velocity split, friction.
#include <sdfcloth/contact/response.h>

#include <gtest/gtest.h>

#include <random>

using namespace sdfcloth;

namespace {

float uniform(std::mt19937& rng, float lo, float hi)
{
    return lo + (hi - lo) * float(rng() >> 8) * (1.f / 16777216.f);
}

} // namespace

TEST(ContactScales, MovingTheVerticesByTheScalesMovesThePointByExactlyTheCorrection)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 1000; ++trial) {
        const int count = 1 + trial % 3;
        float w[3] = {1.f, 0.f, 0.f}, im[3] = {0.f, 0.f, 0.f}, s[3];
        float sum = 0.f;
        for (int k = 0; k < count; ++k) sum += (w[k] = uniform(rng, 0.01f, 1.f));
        for (int k = 0; k < count; ++k) {
            w[k] /= sum;
            im[k] = (trial % 5 == 0 && k == 0 && count > 1) ? 0.f : uniform(rng, 0.1f, 10.f); // some pinned
        }
        ASSERT_TRUE(contactScales(w, im, count, s));
        float moved = 0.f; // sum w_j * s_j: the point moves by this times the correction
        for (int k = 0; k < count; ++k) moved += w[k] * s[k];
        EXPECT_NEAR(moved, 1.f, 1e-5f);
        for (int k = 0; k < count; ++k) {
            if (im[k] == 0.f) EXPECT_EQ(s[k], 0.f) << "a pinned vertex must not move";
        }
    }
}

TEST(ContactScales, HeavierVerticesMoveLess)
{
    const float w[2] = {0.5f, 0.5f}, im[2] = {1.f, 4.f};
    float s[2];
    ASSERT_TRUE(contactScales(w, im, 2, s));
    EXPECT_FLOAT_EQ(s[1] / s[0], 4.f);
}

TEST(ContactScales, NoMovableVertexGivesFalse)
{
    const float w[3] = {0.2f, 0.3f, 0.5f}, im[3] = {0.f, 0.f, 0.f};
    float s[3] = {1.f, 1.f, 1.f};
    EXPECT_FALSE(contactScales(w, im, 3, s));
    EXPECT_EQ(s[0], 0.f);
    EXPECT_EQ(s[2], 0.f);
}

TEST(PbdCorrection, PushesOutByTheDepthOnlyBelowTheShell)
{
    const Vec3f n{0.f, 1.f, 0.f};
    EXPECT_EQ(pbdPointCorrection(-0.01f, n), (Vec3f{0.f, 0.01f, 0.f}));
    EXPECT_EQ(pbdPointCorrection(0.01f, n), Vec3f{});
    EXPECT_NEAR(velocityPointChange(-0.01f, n, 0.002f).y, 5.f, 1e-5f);
}

TEST(SplitResponse, ThePointVelocityBecomesTangentialMinusCOverH)
{
    // eq. 5: v' = v_t - C/h n wherever v.n < -C/h.
    std::mt19937 rng(11);
    const float h = 0.002f;
    for (int trial = 0; trial < 1000; ++trial) {
        const Vec3f n = normalizedOrZero({uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)});
        const float C = uniform(rng, -0.01f, 0.002f);
        const Vec3f t = normalizedOrZero(cross(n, {0.3f, 0.7f, -0.2f})) * uniform(rng, 0.f, 2.f);
        const float vn = uniform(rng, -5.f, 5.f);
        const Vec3f v = t + n * vn;
        bool applied = false;
        const Vec3f dv = splitPointChange(v, n, C, h, Vec3f{}, Friction{}, &applied);
        if (vn < -C / h) {
            ASSERT_TRUE(applied);
            const Vec3f after = v + dv;
            const Vec3f expected = t - n * (C / h);
            EXPECT_NEAR(length(after - expected), 0.f, 1e-5f * (1.f + length(expected)));
        } else {
            EXPECT_FALSE(applied);
            EXPECT_EQ(dv, Vec3f{}) << "a separating point keeps its velocity";
        }
    }
}

TEST(SplitResponse, MovingSurfaceTargetsTheRelativeNormalVelocity)
{
    const Vec3f n{0.f, 1.f, 0.f};
    const Vec3f vs{0.f, 1.f, 0.f}; // the surface rises at 1 m/s
    bool applied = false;
    const Vec3f dv = splitPointChange({0.f, 0.f, 0.f}, n, 0.f, 0.01f, vs, Friction{}, &applied);
    ASSERT_TRUE(applied); // at rest on a rising surface: it would end below it
    EXPECT_NEAR(dv.y, 1.f, 1e-6f);
}

TEST(Friction, StaticHoldsDynamicSlows)
{
    const Friction f{0.5f, 0.25f};
    const Vec3f vt{0.4f, 0.f, 0.f};
    // |vt| = 0.4 <= 0.5 * 1: sticks.
    EXPECT_EQ(frictionChange(vt, 1.f, f), (Vec3f{-0.4f, 0.f, 0.f}));
    // |vt| = 0.4 > 0.5 * 0.5: slides, slowed by 0.25 * 0.5.
    const Vec3f d = frictionChange(vt, 0.5f, f);
    EXPECT_NEAR(d.x, -0.125f, 1e-7f);
    // Never reverses the motion.
    EXPECT_NEAR(frictionChange(vt, 0.5f, Friction{0.f, 100.f}).x, -0.4f, 1e-7f);
    EXPECT_EQ(frictionChange(Vec3f{}, 1.f, f), Vec3f{});
}

TEST(SplitResponse, FrictionActsOnTheTangentialPart)
{
    const Vec3f n{0.f, 1.f, 0.f};
    const Vec3f v{1.f, -1.f, 0.f};
    const float h = 0.01f;
    // Normal change 1 m/s (C = 0); mu_s = 2 holds the 1 m/s slide.
    const Vec3f held = v + splitPointChange(v, n, 0.f, h, Vec3f{}, Friction{2.f, 2.f});
    EXPECT_NEAR(held.x, 0.f, 1e-6f);
    EXPECT_NEAR(held.y, 0.f, 1e-6f);
    const Vec3f slides = v + splitPointChange(v, n, 0.f, h, Vec3f{}, Friction{0.5f, 0.5f});
    EXPECT_NEAR(slides.x, 0.5f, 1e-6f);
}
