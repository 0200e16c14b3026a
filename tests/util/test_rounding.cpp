// util/rounding.h: floorExact and nearbyintExact give std::floor's and std::nearbyint's bits.
#include <sdfcloth/util/rounding.h>

#include <gtest/gtest.h>

#include <cfenv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

std::uint32_t bits(float f)
{
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

std::vector<float> specialValues()
{
    std::vector<float> v = {0.f, -0.f, 0.5f, -0.5f, 1.5f, -1.5f, 2.5f, -2.5f, 0.49999997f, -0.49999997f,
                            1.f, -1.f, 1e-30f, -1e-30f, 8388607.5f, -8388607.5f, 8388608.f, -8388608.f,
                            16777217.f, 1e30f, -1e30f, float(1 << 30), -float(1 << 30),
                            std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
    for (int i = -70000; i <= 70000; ++i) v.push_back(float(i) * 0.25f); // every quarter: ties both ways
    for (int i = 0; i < 1400; ++i) { // around 2^23, where the halves end
        const float f = 8388000.f + 0.5f * float(i);
        v.push_back(f), v.push_back(-f);
    }
    return v;
}

} // namespace

TEST(Rounding, FloorAndNearbyintMatchTheLibraryOnTiesZerosAndLargeValues)
{
    ASSERT_EQ(std::fegetround(), FE_TONEAREST);
    for (const float x : specialValues()) {
        ASSERT_EQ(bits(sdfcloth::floorExact(x)), bits(std::floor(x))) << x;
        ASSERT_EQ(bits(sdfcloth::nearbyintExact(x)), bits(std::nearbyint(x))) << x;
    }
    EXPECT_TRUE(std::isnan(sdfcloth::floorExact(std::numeric_limits<float>::quiet_NaN())));
    EXPECT_TRUE(std::isnan(sdfcloth::nearbyintExact(std::numeric_limits<float>::quiet_NaN())));
}

TEST(Rounding, FloorAndNearbyintMatchTheLibraryOnRandomBitPatterns)
{
    std::mt19937 rng(7);
    for (int n = 0; n < 2000000; ++n) {
        const std::uint32_t u = rng();
        float x;
        std::memcpy(&x, &u, sizeof x);
        if (std::isnan(x)) continue;
        ASSERT_EQ(bits(sdfcloth::floorExact(x)), bits(std::floor(x))) << x;
        ASSERT_EQ(bits(sdfcloth::nearbyintExact(x)), bits(std::nearbyint(x))) << x;
    }
}
