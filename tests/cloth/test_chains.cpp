// Chains: what buildChains makes of a grid and of an irregular mesh (every pair once, a batch's
// chains disjoint, straight runs), and what one chain solve does: a one-link chain is the
// single-pair projection, a whole straight chain is solved in one go where single-pair
// Gauss-Seidel moves a correction a few links, the strain limit touches only links over it,
// and degenerate input changes nothing.
#include <sdfcloth/cloth/chains.h>
#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/errors.h>

#include "cloth/rectangle_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

using namespace sdfcloth;

namespace {


/// Every pair is one chain's link exactly once, consecutive chain vertices are the link's
/// ends, and no vertex is in two chains of one batch.
void expectValidChains(const ChainSet& cs, const std::vector<Edge>& pairs, std::size_t vertexCount)
{
    ASSERT_EQ(cs.links.size(), pairs.size());
    ASSERT_EQ(cs.vertices.size(), cs.links.size() + cs.chainCount());
    ASSERT_EQ(cs.batchOffsets.back(), cs.chainCount());
    std::vector<int> seen(pairs.size(), 0);
    for (std::size_t b = 0; b < cs.batchCount(); ++b) {
        std::vector<char> inBatch(vertexCount, 0);
        for (std::size_t k = cs.batchOffsets[b]; k < cs.batchOffsets[b + 1]; ++k) {
            const std::size_t v0 = cs.vertexOffsets[k], n = cs.vertexOffsets[k + 1] - v0;
            ASSERT_GE(n, 2u);
            for (std::size_t j = 0; j < n; ++j) {
                const std::uint32_t v = cs.vertices[v0 + j];
                EXPECT_FALSE(inBatch[v]) << "vertex " << v << " twice in batch " << b;
                inBatch[v] = 1;
            }
            for (std::size_t j = 0; j + 1 < n; ++j) {
                const std::uint32_t p = cs.links[cs.linkOffset(k) + j];
                ++seen[p];
                const std::uint32_t a = cs.vertices[v0 + j], c = cs.vertices[v0 + j + 1];
                EXPECT_TRUE((pairs[p][0] == a && pairs[p][1] == c) || (pairs[p][0] == c && pairs[p][1] == a))
                    << "chain " << k << " link " << j;
            }
        }
    }
    for (std::size_t p = 0; p < pairs.size(); ++p) EXPECT_EQ(seen[p], 1) << "pair " << p;
}

double maxStrain(const std::vector<Vec3f>& x, const std::vector<std::uint32_t>& chain, const std::vector<float>& rest)
{
    double worst = 0;
    for (std::size_t i = 0; i + 1 < chain.size(); ++i)
        worst = std::max(worst, std::fabs(length(x[chain[i + 1]] - x[chain[i]]) / rest[i] - 1.0));
    return worst;
}

} // namespace

TEST(Chains, AGridsEdgesBecomeItsRowsColumnsAndDiagonals)
{
    const int rows = 7, cols = 9;
    const ClothModel m = test::rectangleGrid(rows, cols);
    const ChainSet cs = buildChains(m.edges.data(), m.edges.size(), m.rest.positions.data(), m.vertexCount());
    expectValidChains(cs, m.edges, m.vertexCount());
    // Every chain is straight at rest (each link's direction the chain's first link's).
    for (std::size_t k = 0; k < cs.chainCount(); ++k) {
        const std::size_t v0 = cs.vertexOffsets[k], n = cs.vertexOffsets[k + 1] - v0;
        const Vec3f d0 = m.rest.positions[cs.vertices[v0 + 1]] - m.rest.positions[cs.vertices[v0]];
        for (std::size_t j = 1; j + 1 < n; ++j) {
            const Vec3f d = m.rest.positions[cs.vertices[v0 + j + 1]] - m.rest.positions[cs.vertices[v0 + j]];
            EXPECT_NEAR(dot(d, d0) / (length(d) * length(d0)), 1.0, 1e-5) << "chain " << k;
        }
    }
    // The rows and the columns are whole chains.
    std::multiset<std::size_t> lengths;
    for (std::size_t k = 0; k < cs.chainCount(); ++k) lengths.insert(cs.vertexOffsets[k + 1] - cs.vertexOffsets[k]);
    EXPECT_GE(lengths.count(std::size_t(cols)), std::size_t(rows));
    EXPECT_GE(lengths.count(std::size_t(rows)), std::size_t(cols));
    // Far fewer chains than edges, and few batches (a colouring needs about 2x the valence).
    EXPECT_LT(cs.chainCount(), m.edges.size() / 3);
    EXPECT_LE(cs.batchCount(), 4u);
}

TEST(Chains, AnIrregularMeshGetsValidChainsToo)
{
    // A grid with jittered vertices and a few edges removed: no straight rows.
    ClothModel m = test::rectangleGrid(12, 12);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> jitter(-0.03f, 0.03f);
    for (Vec3f& p : m.rest.positions) p = p + Vec3f{jitter(rng), 0.f, jitter(rng)};
    std::vector<Edge> pairs;
    for (std::size_t k = 0; k < m.edges.size(); ++k)
        if (k % 7 != 3) pairs.push_back(m.edges[k]);
    const ChainSet cs = buildChains(pairs.data(), pairs.size(), m.rest.positions.data(), m.vertexCount());
    expectValidChains(cs, pairs, m.vertexCount());
    EXPECT_LT(cs.chainCount(), pairs.size() / 2);
    // The same input gives the same chains.
    const ChainSet again = buildChains(pairs.data(), pairs.size(), m.rest.positions.data(), m.vertexCount());
    EXPECT_EQ(again.vertices, cs.vertices);
    EXPECT_EQ(again.links, cs.links);
    EXPECT_EQ(again.batchOffsets, cs.batchOffsets);
}

TEST(Chains, RefusesBadPairs)
{
    const std::vector<Vec3f> x(3, Vec3f{0.f, 0.f, 0.f});
    const std::vector<Edge> outOfRange{{0, 3}}, self{{1, 1}};
    EXPECT_THROW(buildChains(outOfRange.data(), 1, x.data(), 3), ValueError);
    EXPECT_THROW(buildChains(self.data(), 1, x.data(), 3), ValueError);
    const ChainSet none = buildChains(nullptr, 0, x.data(), 3);
    EXPECT_EQ(none.chainCount(), 0u);
}

TEST(ChainSolve, OneLinkIsTheSinglePairProjection)
{
    const std::vector<Vec3f> start{{0.1f, 0.2f, -0.3f}, {0.9f, 0.5f, 0.2f}};
    for (const float compliance : {0.f, 1e-4f}) {
        std::vector<Vec3f> x = start;
        const std::vector<float> w{2.f, 0.5f};
        const std::vector<std::uint32_t> chain{0, 1};
        const std::vector<float> rest{0.7f};
        std::vector<float> lambda{0.f};
        std::vector<double> scratch(kChainScratchPerLink);
        chainDistanceSolve(chain.data(), 2, x.data(), w.data(), rest.data(), lambda.data(), compliance, 0.01f,
                           scratch.data());
        float ref = 0.f;
        const Correction2 d = distanceCorrection(start[1], start[0], w[1], w[0], rest[0], compliance, 0.01f, ref);
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(x[0][k], start[0][k] + d.dx1[k], 1e-6f);
            EXPECT_NEAR(x[1][k], start[1][k] + d.dx0[k], 1e-6f);
        }
        EXPECT_NEAR(lambda[0], ref, 1e-6f * std::max(1.f, std::fabs(ref)));
    }
}

TEST(ChainSolve, AStraightChainIsSolvedInOneGoWhereSinglePairsAreNot)
{
    // A vertical chain of 40 links pinned at the top, every link stretched 5 %.
    const std::size_t n = 41;
    std::vector<Vec3f> start(n);
    std::vector<std::uint32_t> chain(n);
    std::vector<float> w(n, 1.f), rest(n - 1, 0.02f);
    for (std::size_t i = 0; i < n; ++i) {
        chain[i] = std::uint32_t(i);
        start[i] = Vec3f{0.f, -0.021f * float(i), 0.f};
    }
    w[0] = 0.f;
    std::vector<Vec3f> x = start;
    std::vector<float> lambda(n - 1, 0.f);
    std::vector<double> scratch(kChainScratchPerLink * (n - 1));
    chainDistanceSolve(chain.data(), n, x.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f, scratch.data());
    EXPECT_LT(maxStrain(x, chain, rest), 1e-5);
    EXPECT_EQ(x[0][1], 0.f); // the pin
    // One Gauss-Seidel sweep over the single links, top to bottom, leaves most of it.
    std::vector<Vec3f> g = start;
    for (std::size_t i = 0; i + 1 < n; ++i) {
        const Correction2 d = distanceCorrection(g[i], g[i + 1], w[i], w[i + 1], rest[i], 0.f, 0.01f);
        g[i] += d.dx0;
        g[i + 1] += d.dx1;
    }
    EXPECT_GT(maxStrain(g, chain, rest), 0.01);
}

TEST(ChainSolve, ABentChainConvergesInAFewSolves)
{
    // A zig-zag chain (90 degree turns) of 30 links, stretched 10 %, both ends free.
    const std::size_t n = 31;
    std::vector<Vec3f> x(n);
    std::vector<std::uint32_t> chain(n);
    std::vector<float> w(n, 1.f), rest(n - 1, 0.01f);
    for (std::size_t i = 0; i < n; ++i) {
        chain[i] = std::uint32_t(i);
        x[i] = Vec3f{0.011f * float((i + 1) / 2), 0.f, 0.011f * float(i / 2)};
    }
    std::vector<float> lambda(n - 1, 0.f);
    std::vector<double> scratch(kChainScratchPerLink * (n - 1));
    Vec3f momentum{0.f, 0.f, 0.f};
    for (const Vec3f& p : x) momentum += p;
    for (int it = 0; it < 3; ++it)
        chainDistanceSolve(chain.data(), n, x.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f,
                           scratch.data());
    EXPECT_LT(maxStrain(x, chain, rest), 1e-4);
    Vec3f after{0.f, 0.f, 0.f};
    for (const Vec3f& p : x) after += p;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(after[k], momentum[k], 1e-5f); // equal masses: the centre stays
}

TEST(ChainSolve, TheStrainLimitTouchesOnlyLinksOverIt)
{
    // Links 0 and 1 within 8 %, 2 and 3 at 20 %, 4 compressed.
    const std::vector<float> len{1.0f, 1.05f, 1.2f, 1.2f, 0.8f};
    std::vector<Vec3f> x{{0.f, 0.f, 0.f}};
    for (const float l : len) x.push_back(x.back() + Vec3f{l, 0.f, 0.f});
    const std::size_t n = x.size();
    std::vector<std::uint32_t> chain(n);
    for (std::size_t i = 0; i < n; ++i) chain[i] = std::uint32_t(i);
    const std::vector<float> w(n, 1.f), rest(n - 1, 1.f);
    std::vector<double> scratch(kChainScratchPerLink * (n - 1));
    const std::vector<Vec3f> start = x;
    chainStrainLimitSolve(chain.data(), n, x.data(), w.data(), rest.data(), 0.08f, scratch.data());
    // Links 2 and 3 are solved together (straight, so exactly); vertices no active link holds
    // stay, and the middle one, pulled equally from both sides, too. Link 1 is now over the
    // limit (1.17): that is what a second sweep is for.
    EXPECT_NEAR(length(x[3] - x[2]), 1.08f, 1e-5f);
    EXPECT_NEAR(length(x[4] - x[3]), 1.08f, 1e-5f);
    for (const std::size_t i : {0u, 1u, 3u, 5u}) EXPECT_NEAR(length(x[i] - start[i]), 0.f, 1e-6f) << i;
    EXPECT_NEAR(length(x[2] - x[1]), 1.17f, 1e-5f);
    // Nothing over the limit: nothing moves.
    std::vector<Vec3f> y = start;
    chainStrainLimitSolve(chain.data(), n, y.data(), w.data(), rest.data(), 0.5f, scratch.data());
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(length(y[i] - start[i]), 0.f);
}

TEST(ChainSolve, ATautRunBetweenTwoPinsStaysBounded)
{
    // Pins 2.2 m apart, the middle vertex 0.1 mm off the line, links of rest 1: both links
    // 10 % long and nearly parallel, so the linearised system is nearly singular (its exact
    // solve would move the middle about 220 m). The solve falls back to the links one by one.
    const std::vector<std::uint32_t> chain{0, 1, 2};
    const std::vector<float> w{0.f, 1.f, 0.f}, rest{1.f, 1.f};
    std::vector<double> scratch(kChainScratchPerLink * 2);
    for (const float offset : {1e-4f, 0.f}) {
        const std::vector<Vec3f> start{{0.f, 0.f, 0.f}, {1.1f, offset, 0.f}, {2.2f, 0.f, 0.f}};
        std::vector<Vec3f> x = start;
        chainStrainLimitSolve(chain.data(), 3, x.data(), w.data(), rest.data(), 0.08f, scratch.data());
        EXPECT_LT(length(x[1] - start[1]), 0.05f) << offset;
        std::vector<Vec3f> y = start;
        std::vector<float> lambda(2, 0.f);
        chainDistanceSolve(chain.data(), 3, y.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f,
                           scratch.data());
        EXPECT_LT(length(y[1] - start[1]), 0.2f) << offset;
        for (const Vec3f& p : y) EXPECT_TRUE(isFinite(p));
        for (const float l : lambda) EXPECT_TRUE(std::isfinite(l));
        EXPECT_EQ(y[0][0], 0.f);
        EXPECT_EQ(y[2][0], 2.2f);
    }
    // A V that is not taut (the middle 0.5 m off the line) is solved together: both links at rest.
    std::vector<Vec3f> v{{0.f, 0.f, 0.f}, {0.8f, 0.9f, 0.f}, {1.6f, 0.f, 0.f}};
    std::vector<float> lambda(2, 0.f);
    for (int it = 0; it < 4; ++it)
        chainDistanceSolve(chain.data(), 3, v.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f,
                           scratch.data());
    EXPECT_NEAR(length(v[1] - v[0]), 1.f, 1e-4f);
    EXPECT_NEAR(length(v[2] - v[1]), 1.f, 1e-4f);
}

TEST(ChainSolve, DegenerateInputChangesNothingAndStaysFinite)
{
    std::vector<double> scratch(kChainScratchPerLink * 3);
    const std::vector<std::uint32_t> chain{0, 1, 2, 3};
    const std::vector<float> rest(3, 1.f);
    {
        // Coincident points on link 0, both ends of link 2 pinned: those links do nothing, link 1 is solved.
        std::vector<Vec3f> x{{0.f, 0.f, 0.f}, {0.f, 0.f, 0.f}, {2.f, 0.f, 0.f}, {3.f, 0.f, 0.f}};
        const std::vector<float> w{1.f, 1.f, 0.f, 0.f};
        std::vector<float> lambda(3, 0.f);
        chainDistanceSolve(chain.data(), 4, x.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f,
                           scratch.data());
        for (const Vec3f& p : x) EXPECT_TRUE(isFinite(p));
        EXPECT_EQ(x[2][0], 2.f);
        EXPECT_EQ(x[3][0], 3.f);
        EXPECT_NEAR(length(x[2] - x[1]), 1.f, 1e-5f);
        EXPECT_EQ(lambda[0], 0.f);
        EXPECT_EQ(lambda[2], 0.f);
    }
    {
        // A non-finite position: its links do nothing, the others are solved, nothing new turns
        // non-finite.
        std::vector<Vec3f> x{{0.f, 0.f, 0.f}, {NAN, 0.f, 0.f}, {2.f, 0.f, 0.f}, {3.5f, 0.f, 0.f}};
        const std::vector<float> w(4, 1.f);
        std::vector<float> lambda(3, 0.f);
        chainDistanceSolve(chain.data(), 4, x.data(), w.data(), rest.data(), lambda.data(), 0.f, 0.01f,
                           scratch.data());
        EXPECT_EQ(x[0][0], 0.f);
        EXPECT_NEAR(length(x[3] - x[2]), 1.f, 1e-5f);
        EXPECT_TRUE(isFinite(x[2]) && isFinite(x[3]));
        for (float l : lambda) EXPECT_TRUE(std::isfinite(l));
    }
    {
        // A one-vertex chain is nothing to do.
        std::vector<Vec3f> x{{1.f, 2.f, 3.f}};
        const std::vector<float> w{1.f};
        chainDistanceSolve(chain.data(), 1, x.data(), w.data(), rest.data(), nullptr, 0.f, 0.01f, scratch.data());
        EXPECT_EQ(x[0][1], 2.f);
    }
}
