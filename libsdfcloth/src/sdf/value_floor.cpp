#include "value_floor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace sdfcloth::detail {
namespace {

/// Floor division by 8 (index -> cell), for negative indices too.
inline int cellOf(int i) { return (i & ~7) / 8; }

} // namespace

ValueFloor::ValueFloor(const openvdb::FloatGrid& grid, std::size_t maxCells)
{
    const openvdb::FloatTree& tree = grid.tree();
    mBackground = tree.background();
    std::vector<const openvdb::FloatTree::LeafNodeType*> leaves;
    leaves.reserve(tree.leafCount());
    for (auto it = tree.cbeginLeaf(); it; ++it) leaves.push_back(&*it);

    // The box: every leaf, and every tile that is not the background (an interior tile of a
    // level set; any tile of another grid). Tiles are visited above the leaf level only.
    openvdb::CoordBBox box;
    for (const auto* leaf : leaves) box.expand(leaf->getNodeBoundingBox());
    struct Tile {
        openvdb::CoordBBox bbox;
        float value;
    };
    std::vector<Tile> tiles;
    auto it = tree.cbeginValueAll();
    it.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1); // tiles, not voxels
    for (; it; ++it) {
        if (*it == mBackground) continue;
        openvdb::CoordBBox b;
        it.getBoundingBox(b);
        tiles.push_back({b, *it});
        box.expand(b);
    }
    if (box.empty()) return; // every value is the background
    const openvdb::Coord lo(cellOf(box.min().x()), cellOf(box.min().y()), cellOf(box.min().z()));
    const openvdb::Coord hi(cellOf(box.max().x()), cellOf(box.max().y()), cellOf(box.max().z()));
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= double(hi[a]) - double(lo[a]) + 1.0;
    if (cells > double(maxCells)) return;
    mOrigin = lo;
    for (int a = 0; a < 3; ++a) mDim[a] = hi[a] - lo[a] + 1;
    mCellMin.assign(std::size_t(cells), mBackground);
    mSlot.assign(std::size_t(cells), -1);
    float ceiling = mBackground;
    for (const Tile& t : tiles) {
        ceiling = std::max(ceiling, t.value);
        const openvdb::Coord a(cellOf(t.bbox.min().x()), cellOf(t.bbox.min().y()), cellOf(t.bbox.min().z()));
        const openvdb::Coord b(cellOf(t.bbox.max().x()), cellOf(t.bbox.max().y()), cellOf(t.bbox.max().z()));
        for (int i = a.x(); i <= b.x(); ++i)
            for (int j = a.y(); j <= b.y(); ++j)
                for (int k = a.z(); k <= b.z(); ++k) {
                    float& m = mCellMin[cellIndex(i - lo.x(), j - lo.y(), k - lo.z())];
                    m = std::min(m, t.value);
                }
    }
    // Each leaf writes its own cell and slot: no two leaves share one, so the result does not
    // depend on the thread count.
    mBlockMin.resize(leaves.size());
    std::vector<float> leafMax(leaves.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t n = r.begin(); n != r.end(); ++n) {
            const float* v = leaves[n]->buffer().data();
            std::array<float, 64>& blocks = mBlockMin[n];
            blocks.fill(std::numeric_limits<float>::infinity());
            float all = std::numeric_limits<float>::infinity();
            float most = -std::numeric_limits<float>::infinity();
            for (int i = 0; i < 8; ++i)
                for (int j = 0; j < 8; ++j)
                    for (int k = 0; k < 8; ++k) {
                        const float x = v[(i << 6) | (j << 3) | k];
                        float& b = blocks[((i >> 1) << 4) | ((j >> 1) << 2) | (k >> 1)];
                        b = x < b ? x : b;
                        all = x < all ? x : all;
                        most = x > most ? x : most;
                    }
            leafMax[n] = most;
            const openvdb::Coord o = leaves[n]->origin();
            const std::size_t c = cellIndex(cellOf(o.x()) - lo.x(), cellOf(o.y()) - lo.y(), cellOf(o.z()) - lo.z());
            mCellMin[c] = all;
            mSlot[c] = std::int32_t(n);
        }
    });
    for (const float m : leafMax) ceiling = std::max(ceiling, m);
    mCeiling = ceiling;
}

float ValueFloor::leastAtLeast(const openvdb::Coord& lo, const openvdb::Coord& hi, float level) const
{
    constexpr float kNone = -std::numeric_limits<float>::infinity();
    if (empty() || !(level == level)) return kNone;
    float least = std::numeric_limits<float>::infinity();
    const int c0[3] = {cellOf(lo.x()), cellOf(lo.y()), cellOf(lo.z())};
    const int c1[3] = {cellOf(hi.x()), cellOf(hi.y()), cellOf(hi.z())};
    for (int ci = c0[0]; ci <= c1[0]; ++ci)
        for (int cj = c0[1]; cj <= c1[1]; ++cj)
            for (int ck = c0[2]; ck <= c1[2]; ++ck) {
                const int i = ci - mOrigin.x(), j = cj - mOrigin.y(), k = ck - mOrigin.z();
                if (i < 0 || j < 0 || k < 0 || i >= mDim[0] || j >= mDim[1] || k >= mDim[2]) {
                    if (!(mBackground >= level)) return kNone;
                    least = std::min(least, mBackground);
                    continue;
                }
                const std::size_t c = cellIndex(i, j, k);
                if (mCellMin[c] >= level) {
                    least = std::min(least, mCellMin[c]);
                    continue;
                }
                const std::int32_t slot = mSlot[c];
                if (slot < 0) return kNone; // a tile below the level
                // The 2^3 blocks of this leaf that the box covers.
                const int o[3] = {ci * 8, cj * 8, ck * 8};
                int b0[3], b1[3];
                for (int a = 0; a < 3; ++a) {
                    b0[a] = (std::max(lo[a], o[a]) - o[a]) >> 1;
                    b1[a] = (std::min(hi[a], o[a] + 7) - o[a]) >> 1;
                }
                const std::array<float, 64>& blocks = mBlockMin[std::size_t(slot)];
                for (int bi = b0[0]; bi <= b1[0]; ++bi)
                    for (int bj = b0[1]; bj <= b1[1]; ++bj)
                        for (int bk = b0[2]; bk <= b1[2]; ++bk) {
                            const float b = blocks[(bi << 4) | (bj << 2) | bk];
                            if (!(b >= level)) return kNone;
                            least = std::min(least, b);
                        }
            }
    return least;
}

std::size_t ValueFloor::memoryBytes() const
{
    return mCellMin.size() * sizeof(float) + mSlot.size() * sizeof(std::int32_t) +
           mBlockMin.size() * sizeof(std::array<float, 64>);
}

} // namespace sdfcloth::detail
