// colorConstraints(): validity (no colour shares a vertex), completeness, determinism and
// colour counts on meshes whose structure is known.
#include <sdfcloth/cloth/coloring.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

using namespace sdfcloth;

namespace {

/// Checks every structural promise of the header; returns the colour count.
std::size_t checkColoring(const Coloring& col, const std::vector<std::uint32_t>& verts, int k, std::size_t nv)
{
    const std::size_t count = verts.size() / std::size_t(k);
    EXPECT_EQ(col.offsets.size(), col.colorCount() + 1);
    EXPECT_EQ(col.offsets.front(), 0u);
    EXPECT_EQ(col.offsets.back(), count);
    EXPECT_EQ(col.order.size(), count);
    std::vector<int> seen(count, 0);
    for (std::size_t c = 0; c < col.colorCount(); ++c) {
        EXPECT_LT(col.offsets[c], col.offsets[c + 1]) << "empty colour " << c;
        std::vector<char> touched(nv, 0);
        for (std::uint32_t i = col.offsets[c]; i < col.offsets[c + 1]; ++i) {
            const std::uint32_t q = col.order[i];
            EXPECT_LT(q, count);
            if (q >= count) continue;
            ++seen[q];
            if (i > col.offsets[c]) EXPECT_LT(col.order[i - 1], q) << "colour " << c << " not increasing";
            // A repeated vertex inside one constraint is allowed; across constraints it is not.
            std::set<std::uint32_t> own(verts.begin() + q * k, verts.begin() + (q + 1) * k);
            for (std::uint32_t v : own) {
                EXPECT_FALSE(touched[v]) << "colour " << c << " shares vertex " << v;
                touched[v] = 1;
            }
        }
    }
    for (std::size_t q = 0; q < count; ++q) EXPECT_EQ(seen[q], 1) << "constraint " << q;
    return col.colorCount();
}

/// Edges of a rows x cols grid triangulated like makeRectangleMesh (alternating diagonal).
std::vector<std::uint32_t> gridEdges(int rows, int cols)
{
    std::vector<std::uint32_t> e;
    auto id = [&](int r, int c) { return std::uint32_t(r * cols + c); };
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            if (c + 1 < cols) e.insert(e.end(), {id(r, c), id(r, c + 1)});
            if (r + 1 < rows) e.insert(e.end(), {id(r, c), id(r + 1, c)});
            if (r + 1 < rows && c + 1 < cols) {
                if ((r + c) % 2 == 0) e.insert(e.end(), {id(r, c), id(r + 1, c + 1)});
                else e.insert(e.end(), {id(r, c + 1), id(r + 1, c)});
            }
        }
    return e;
}

} // namespace

TEST(Coloring, RandomConstraintsAreValidAndComplete)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 40; ++trial) {
        const int k = 1 + int(rng() % 4);
        const std::size_t nv = 5 + rng() % 200;
        const std::size_t count = rng() % 600;
        std::vector<std::uint32_t> v(count * std::size_t(k));
        for (auto& x : v) x = std::uint32_t(rng() % nv);
        const Coloring col = colorConstraints(v.data(), count, k, nv);
        checkColoring(col, v, k, nv);
    }
}

TEST(Coloring, GreedyTakesTheSmallestFreeColour)
{
    // Chain 0-1, 1-2, 2-3, 3-4: greedy alternates 0, 1, 0, 1. A disjoint pair 5-6 takes 0.
    const std::vector<std::uint32_t> v{0, 1, 1, 2, 2, 3, 3, 4, 5, 6};
    const Coloring col = colorConstraints(v.data(), 5, 2, 7);
    ASSERT_EQ(col.colorCount(), 2u);
    EXPECT_EQ(col.order, (std::vector<std::uint32_t>{0, 2, 4, 1, 3}));
    EXPECT_EQ(col.offsets, (std::vector<std::uint32_t>{0, 3, 5}));
}

TEST(Coloring, DeterministicAcrossCalls)
{
    std::mt19937 rng(11);
    std::vector<std::uint32_t> v(3000 * 4);
    for (auto& x : v) x = std::uint32_t(rng() % 900);
    const Coloring a = colorConstraints(v.data(), 3000, 4, 900);
    const Coloring b = colorConstraints(v.data(), 3000, 4, 900);
    EXPECT_EQ(a.order, b.order);
    EXPECT_EQ(a.offsets, b.offsets);
}

TEST(Coloring, GridStretchNeedsFewColours)
{
    const int rows = 30, cols = 28;
    const std::vector<std::uint32_t> e = gridEdges(rows, cols);
    const std::size_t n = checkColoring(colorConstraints(e.data(), e.size() / 2, 2, std::size_t(rows * cols)), e, 2,
                                        std::size_t(rows * cols));
    // Largest valence of this triangulation is 8, so at least 8 colours; greedy stays close.
    EXPECT_GE(n, 8u);
    EXPECT_LE(n, 12u);
    std::printf("grid %dx%d stretch: %zu edges, %zu colours\n", rows, cols, e.size() / 2, n);
}

TEST(Coloring, MoreThan64ColoursGrowTheMask)
{
    // A star: 150 constraints all share vertex 0, so each needs its own colour.
    std::vector<std::uint32_t> v;
    for (std::uint32_t i = 1; i <= 150; ++i) v.insert(v.end(), {0, i});
    // Then a chain among the leaves, which may reuse the low colours.
    for (std::uint32_t i = 1; i < 150; ++i) v.insert(v.end(), {i, i + 1});
    const Coloring col = colorConstraints(v.data(), v.size() / 2, 2, 151);
    EXPECT_GE(checkColoring(col, v, 2, 151), 150u);
    EXPECT_LE(col.colorCount(), 152u);
}

TEST(Coloring, EmptyInputHasNoColours)
{
    const Coloring col = colorConstraints(nullptr, 0, 2, 10);
    EXPECT_EQ(col.colorCount(), 0u);
    EXPECT_TRUE(col.order.empty());
}

TEST(Coloring, RejectsBadInput)
{
    const std::vector<std::uint32_t> v{0, 5};
    EXPECT_THROW(colorConstraints(v.data(), 1, 2, 5), ValueError); // 5 is out of range
    EXPECT_THROW(colorConstraints(v.data(), 1, 0, 10), ValueError);
    EXPECT_THROW(colorConstraints(nullptr, 1, 2, 10), ValueError);
    EXPECT_NO_THROW(colorConstraints(v.data(), 1, 2, 6));
}
