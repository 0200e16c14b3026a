// Keyframed rigid motion: slerp and Euler rotations, the pivot, Catmull-Rom keys, appending.
#include <sdfcloth/sim/keyframes.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sdfcloth;

namespace {

/// The angle, degrees, of the rotation taking a's frame to b's (R_b R_a^T), from its trace.
double angleBetween(const RigidTransform& a, const RigidTransform& b)
{
    double trace = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) trace += double(b.r[i * 3 + k]) * double(a.r[i * 3 + k]);
    return std::acos(std::max(-1.0, std::min(1.0, (trace - 1.0) / 2.0))) * 180.0 / 3.14159265358979323846;
}

/// The unit axis of R_b R_a^T (from its skew part).
Vec3f axisBetween(const RigidTransform& a, const RigidTransform& b)
{
    double m[9] = {};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) m[i * 3 + j] += double(b.r[i * 3 + k]) * double(a.r[j * 3 + k]);
    const Vec3f v{float(m[7] - m[5]), float(m[2] - m[6]), float(m[3] - m[1])};
    return v / length(v);
}

float maxDiff(const RigidTransform& a, const RigidTransform& b)
{
    float d = length(a.t - b.t);
    for (int i = 0; i < 9; ++i) d = std::max(d, std::fabs(a.r[i] - b.r[i]));
    return d;
}

} // namespace

TEST(RigidTrack, KeysAreHitExactlyAndHeldOutsideThem)
{
    for (const auto rotation : {RotationInterpolation::Slerp, RotationInterpolation::Euler}) {
        for (const auto interp : {KeyInterpolation::Linear, KeyInterpolation::CatmullRom}) {
            RigidTrackSettings s;
            s.rotation = rotation;
            s.interpolation = interp;
            const RigidTrack track({RigidKey{0.0, {0, 0, 0}, {10, 20, 30}}, RigidKey{1.0, {1, 2, 3}, {-40, 50, 60}},
                                    RigidKey{3.0, {0, 1, 0}, {0, 90, 100}}},
                                   s);
            RigidTrackSettings euler;
            euler.rotation = RotationInterpolation::Euler;
            for (const RigidKey& k : track.keys()) {
                // At a key, the quaternion path and the Euler path give the key's own rotation.
                const RigidTransform at = track.at(k.time);
                const RigidTransform ref = RigidTrack({k}, euler).at(0.0);
                EXPECT_LT(maxDiff(at, ref), 1e-6f) << toString(rotation) << " " << toString(interp) << " t " << k.time;
            }
            EXPECT_EQ(maxDiff(track.at(-1.0), track.at(0.0)), 0.f);
            EXPECT_EQ(maxDiff(track.at(7.0), track.at(3.0)), 0.f);
        }
    }
}

TEST(RigidTrack, SlerpTurnsAboutOneAxisAtASteadyRateAndEulerDoesNot)
{
    // 0 -> (90, 90, 0) is one rotation of 120 degrees about (1, 1, -1) / sqrt(3): by slerp a
    // steady share of it over time, about that one axis; per Euler angle the axis wanders.
    const std::vector<RigidKey> keys{RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{1.0, {}, {90, 90, 0}}};
    const RigidTrack slerp(keys);
    RigidTrackSettings es;
    es.rotation = RotationInterpolation::Euler;
    const RigidTrack euler(keys, es);
    const RigidTransform r0 = slerp.at(0.0), r1 = slerp.at(1.0);
    const double total = angleBetween(r0, r1);
    EXPECT_NEAR(total, 120.0, 1e-3);
    const Vec3f axis = axisBetween(r0, r1);
    float eulerAxisDrift = 0.f;
    for (const double t : {0.25, 0.5, 0.75}) {
        EXPECT_NEAR(angleBetween(r0, slerp.at(t)), t * total, 1e-3) << t;
        EXPECT_LT(length(axisBetween(r0, slerp.at(t)) - axis), 1e-4f) << t;
        eulerAxisDrift = std::max(eulerAxisDrift, length(axisBetween(r0, euler.at(t)) - axis));
    }
    EXPECT_GT(eulerAxisDrift, 0.05f);
    // About one axis the two agree.
    const std::vector<RigidKey> spin{RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{2.0, {}, {0, 170, 0}}};
    for (const double t : {0.3, 1.0, 1.7})
        EXPECT_LT(maxDiff(RigidTrack(spin).at(t), RigidTrack(spin, es).at(t)), 2e-6f) << t;
}

TEST(RigidTrack, TheRotationTurnsAboutThePivot)
{
    RigidTrackSettings s;
    s.pivot = {1, 0, 0};
    const RigidTrack track({RigidKey{0.0, {}, {}}, RigidKey{1.0, {0, 0.5f, 0}, {0, 90, 0}}}, s);
    const RigidTransform x = track.at(1.0);
    const Vec3f pivot = x.apply({1, 0, 0}), p = x.apply({2, 0, 0});
    EXPECT_LT(length(pivot - Vec3f{1, 0.5f, 0}), 1e-6f); // the pivot only translates
    EXPECT_LT(length(p - Vec3f{1, 0.5f, -1}), 1e-6f);    // +X about Y by 90 degrees is -Z
    EXPECT_LT(length(x.applyInverse(p) - Vec3f{2, 0, 0}), 1e-6f);
    RigidTrackSettings bad;
    bad.pivot = {std::nanf(""), 0, 0};
    EXPECT_THROW(RigidTrack({RigidKey{}}, bad), ValueError);
}

TEST(RigidTrack, CatmullRomKeepsTheVelocityContinuousAcrossKeys)
{
    // Uneven keys along a bent path: linear keys jump in velocity at the middle key, the
    // spline does not; through keys on a line at constant speed the spline is that line.
    // Spin rates 40, 120 and -67 degrees/s between the keys.
    const std::vector<RigidKey> keys{RigidKey{0.0, {0, 0, 0}, {}}, RigidKey{1.0, {1, 0, 0}, {0, 40, 0}},
                                     RigidKey{1.5, {1, 1, 0}, {0, 100, 0}}, RigidKey{3.0, {2, 1, 0}, {0, 0, 0}}};
    RigidTrackSettings cr;
    cr.interpolation = KeyInterpolation::CatmullRom;
    const RigidTrack spline(keys, cr), linear(keys);
    const double h = 1e-4;
    const auto velocityJump = [&](const RigidTrack& t, double at) {
        const Vec3f before = (t.at(at).t - t.at(at - h).t) / float(h);
        const Vec3f after = (t.at(at + h).t - t.at(at).t) / float(h);
        return length(after - before);
    };
    // (Angles from float matrices: a step of 1 degree or so keeps their round-off small.)
    const double hs = 1e-2;
    const auto spinJump = [&](const RigidTrack& t, double at) {
        return std::fabs(angleBetween(t.at(at - hs), t.at(at)) - angleBetween(t.at(at), t.at(at + hs))) / hs;
    };
    for (const double at : {1.0, 1.5}) {
        EXPECT_GT(velocityJump(linear, at), 0.5f) << at;
        EXPECT_LT(velocityJump(spline, at), 0.01f) << at;
        EXPECT_GT(spinJump(linear, at), 30.0) << at; // degrees/s
        EXPECT_LT(spinJump(spline, at), 8.0) << at;
    }
    const RigidTrack line({RigidKey{0.0, {0, 0, 0}, {}}, RigidKey{1.0, {1, 0, 0}, {}}, RigidKey{3.0, {3, 0, 0}, {}}}, cr);
    for (const double t : {0.2, 0.7, 1.3, 2.6}) EXPECT_NEAR(line.at(t).t.x, float(t), 1e-5f) << t;
}

TEST(RigidTrack, SlerpRefusesKeysHalfATurnApartAndEulerTakesThem)
{
    const std::vector<RigidKey> keys{RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{1.0, {}, {0, 270, 0}}};
    try {
        RigidTrack track(keys);
        FAIL() << "slerp took 270 degrees between two keys";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("keys 0 and 1 turn by 270 degrees"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("rotation: euler"), std::string::npos) << e.what();
    }
    // Less than half a turn about every axis, but two degrees apart as rotations.
    try {
        RigidTrack track({RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{1.0, {}, {179, 179, 179}}});
        FAIL() << "slerp took (179, 179, 179) for a 2 degree turn";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("along their Euler angles but by 2 as rotations"), std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(RigidTrack({RigidKey{0.0, {}, {0, 0, 0}}, RigidKey{1.0, {}, {90, 90, 90}}}));
    RigidTrackSettings es;
    es.rotation = RotationInterpolation::Euler;
    const RigidTrack euler(keys, es);
    const Vec3f p = euler.at(1.0 / 3.0).apply({1, 0, 0});
    EXPECT_LT(length(p - Vec3f{0, 0, -1}), 1e-6f); // 90 degrees of the 270 a third of the way
}

TEST(RigidTrack, AppendedKeysExtendTheTrackAndBadOnesLeaveIt)
{
    RigidTrack track({RigidKey{0.0, {}, {}}});
    track.append(RigidKey{1.0, {1, 0, 0}, {0, 90, 0}});
    EXPECT_LT(maxDiff(track.at(0.5), RigidTrack({RigidKey{0.0, {}, {}}, RigidKey{1.0, {1, 0, 0}, {0, 90, 0}}}).at(0.5)),
              1e-7f);
    EXPECT_THROW(track.append(RigidKey{1.0, {}, {}}), ValueError);           // not after the last
    EXPECT_THROW(track.append(RigidKey{2.0, {}, {0, 300, 0}}), ValueError);  // half a turn and more
    EXPECT_THROW(track.append(RigidKey{2.0, {std::nanf(""), 0, 0}, {}}), ValueError);
    EXPECT_EQ(track.keys().size(), 2u);
    track.append(RigidKey{2.0, {}, {0, 180 - 1, 0}});
    EXPECT_EQ(track.keys().size(), 3u);
    EXPECT_NEAR(angleBetween(track.at(1.0), track.at(2.0)), 89.0, 1e-3);
}
