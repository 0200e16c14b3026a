// Lower bounds of a grid's voxel values over index boxes (internal to sdf/vdb_sdf.cpp).
//
// A narrow-band level set saturates at +background a few voxels from the surface, so phi at an
// element's centre cannot say that the element is farther from the solid than the band is
// wide, and a Lipschitz test (phi(centre) - L r > level) never culls an element whose radius
// exceeds the band. The floor answers the question the test stands for directly: is every
// voxel value the interpolant could read over a box at least `level`? Trilinear and B-spline
// interpolation are convex combinations of the voxels they read, so phi can then not fall
// below `level` anywhere in the box (up to the round-off of the weighted sum, which the caller
// pads). The answer is exact, never drops a point below `level`, and does not depend on the
// band's width.
#pragma once

#include <openvdb/openvdb.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace sdfcloth::detail {

/// Per leaf-sized cell (8^3 voxels) of the index box holding every leaf and every tile whose
/// value is not the background: the minimum of its 512 values, active and inactive alike (a
/// tile's value where the cell has no leaf); and per leaf, the minima of its 64 blocks of 2^3
/// voxels. Outside that box every value is the background. Memory: 8 bytes per cell plus
/// 256 bytes per leaf (1/8 of the leaf's own values).
class ValueFloor {
public:
    ValueFloor() = default;
    /// One parallel pass over the leaves and one serial pass over the tiles. Leaves the floor
    /// empty() when the box would hold more than maxCells cells (a grid with tiles far from
    /// its band); queries then answer false.
    ValueFloor(const openvdb::FloatGrid& grid, std::size_t maxCells);

    bool empty() const { return mCellMin.empty(); }
    /// When every voxel value with index in [lo, hi] (inclusive, per axis) is >= level, a lower
    /// bound of them that is >= level: the least of the cell minima (and, in cells whose
    /// minimum is below level, of the 2^3 block minima) over the box. Else -infinity, which
    /// says nothing. Reads at most (hi - lo) / 8 + 2 cells per axis; stops at the first value
    /// below level.
    float leastAtLeast(const openvdb::Coord& lo, const openvdb::Coord& hi, float level) const;
    /// The largest value of the grid: its background, tiles and voxels, active and inactive;
    /// +infinity when empty().
    float ceiling() const { return mCeiling; }
    std::size_t memoryBytes() const;

private:
    openvdb::Coord mOrigin; ///< cell coordinates (index >> 3) of cell (0, 0, 0)
    int mDim[3] = {0, 0, 0};
    float mBackground = 0.f;
    float mCeiling = std::numeric_limits<float>::infinity();
    std::vector<float> mCellMin;          ///< (cells) in cellIndex() order: k fastest
    std::vector<std::int32_t> mSlot;      ///< (cells) the cell's leaf in mBlockMin, -1 for a tile
    std::vector<std::array<float, 64>> mBlockMin; ///< (leaves) minima of the 2^3 blocks

    std::size_t cellIndex(int ci, int cj, int ck) const
    {
        return (std::size_t(ci) * std::size_t(mDim[1]) + std::size_t(cj)) * std::size_t(mDim[2]) + std::size_t(ck);
    }
};

} // namespace sdfcloth::detail
