#include "far_field.h"

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <vector>

namespace sdfcloth::detail {
namespace {

using openvdb::Coord;
using openvdb::CoordBBox;

/// volumeToMesh's adaptivity (0: one quad per voxel face crossing; 1: the coarsest).
constexpr double kMeshAdaptivity = 0.0;

/// Coarse far-field value at fine index point (i, j, k): trilinear, as queries read it.
template <typename Acc>
float coarseAt(Acc& acc, const openvdb::Vec3d& fineIndex, double invFactor)
{
    return float(openvdb::tools::BoxSampler::sample(acc, fineIndex * invFactor));
}

} // namespace

FarFieldScan scanFarField(const openvdb::FloatGrid& fine)
{
    FarFieldScan out;
    const float bg = fine.background();
    if (!(bg > 0.f)) {
        out.reason = "background is not positive (not a level set)";
        return out;
    }
    if (fine.activeVoxelCount() == 0) {
        out.reason = "empty grid";
        return out;
    }
    const CoordBBox active = fine.evalActiveVoxelBoundingBox();

    // Where is the grid negative, and what value does it saturate to inside? That is the
    // inactive negative value: -background for symmetric bands, -(interior band) for a bake
    // with a wider interior band. Leaves are scanned from their buffers, tiles by a tile-only
    // iterator (no per-voxel walk).
    CoordBBox neg;
    float sat = 0.f;
    for (auto leaf = fine.tree().cbeginLeaf(); leaf; ++leaf) {
        const float* d = leaf->buffer().data();
        const auto& mask = leaf->getValueMask();
        const Coord o = leaf->origin();
        for (int n = 0; n < 512; ++n) {
            if (!(d[n] < 0.f)) continue;
            neg.expand(o + Coord(n >> 6, (n >> 3) & 7, n & 7));
            if (!mask.isOn(n)) sat = std::min(sat, d[n]);
        }
    }
    {
        auto it = fine.tree().cbeginValueAll();
        it.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
        for (; it; ++it) {
            if (!(*it < 0.f)) continue;
            CoordBBox b;
            it.getBoundingBox(b);
            neg.expand(b);
            if (!it.isValueOn()) sat = std::min(sat, *it);
        }
    }
    const bool saturated = sat < 0.f;
    out.saturatedValue = sat;
    if (neg.empty()) {
        out.reason = "no interior (no negative values: an open surface or an unsigned grid)";
        return out;
    }
    // A closed solid's negative region lies strictly inside the band's box (the outermost band
    // voxels are outside the surface). Negative values on that box's faces mean the band runs
    // into the grid's edge (a cropped solid) or a one-sided surface: no inside to fill.
    for (int c = 0; c < 3; ++c) {
        if (neg.min()[c] <= active.min()[c] || neg.max()[c] >= active.max()[c]) {
            out.reason = "interior not closed (negative values reach the edge of the band)";
            return out;
        }
    }
    if (!saturated) {
        out.reason = "no interior deeper than the band (nothing saturates)";
        return out;
    }
    return out;
}

FarFieldBuild buildFarField(const openvdb::FloatGrid& fine, std::size_t maxVoxels)
{
    FarFieldBuild out;
    const FarFieldScan scan = scanFarField(fine);
    out.saturatedValue = scan.saturatedValue;
    if (!scan.reason.empty()) {
        out.reason = scan.reason;
        return out;
    }
    const float sat = scan.saturatedValue;
    const CoordBBox active = fine.evalActiveVoxelBoundingBox();

    // The coarse voxel: 4 fine voxels (the band is typically 3), more when the band's box would
    // hold over maxVoxels coarse voxels (the interior is filled, so the box bounds its count).
    const openvdb::Coord dim = active.dim();
    const double boxVoxels = double(dim.x()) * double(dim.y()) * double(dim.z());
    const double budget = double(std::max<std::size_t>(maxVoxels, 1));
    out.factor = std::max(4, int(std::ceil(std::cbrt(boxVoxels / budget))));
    const double invFactor = 1.0 / out.factor;
    openvdb::math::Transform::Ptr xf = fine.transform().copy();
    xf->preScale(double(out.factor)); // coarse index c <-> fine index factor * c

    openvdb::FloatGrid::Ptr coarse;
    try {
        // What tools::levelSetRebuild does (volumeToMesh of the zero crossing, meshToVolume onto
        // another transform). Not adaptive: on a sphere of 20 voxels' radius adaptivity 0.3 cut
        // meshToVolume's time 5x but took the far field's error from 0.09 to 0.35 coarse voxels
        // and its direction from 12 to 58 degrees off. Bands: 2 coarse voxels outside (the
        // sign; nothing reads further out) and an infinite interior band, which fills the
        // inside. Its sign is meshToVolume's flood fill: through the holes of a winding-number
        // bake it leaks, and the check below refuses the result.
        std::vector<openvdb::Vec3s> points;
        std::vector<openvdb::Vec3I> triangles;
        std::vector<openvdb::Vec4I> quads;
        openvdb::tools::volumeToMesh(fine, points, triangles, quads, 0.0, kMeshAdaptivity);
        if (points.empty()) {
            out.reason = "no zero crossing to mesh";
            return out;
        }
        coarse = openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(*xf, points, triangles, quads, 2.f,
                                                                               std::numeric_limits<float>::max());
    } catch (const std::exception& e) {
        out.reason = std::string("rebuild failed: ") + e.what();
        return out;
    }
    if (!coarse || coarse->activeVoxelCount() == 0) {
        out.reason = "rebuild produced an empty grid";
        return out;
    }

    // The rebuilt sign must agree with the grid's where the grid is saturated inside (a leaking
    // mesh would flood the inside as outside): checked on every tile and every 4th voxel.
    auto cacc = coarse->getConstUnsafeAccessor();
    auto facc = fine.getConstUnsafeAccessor();
    std::size_t checked = 0, wrong = 0;
    for (auto leaf = fine.tree().cbeginLeaf(); leaf; ++leaf) {
        const float* d = leaf->buffer().data();
        const Coord o = leaf->origin();
        for (int n = 0; n < 512; ++n) {
            const Coord ijk = o + Coord(n >> 6, (n >> 3) & 7, n & 7);
            if (!(d[n] <= sat) || ((ijk.x() | ijk.y() | ijk.z()) & 3)) continue;
            ++checked;
            wrong += coarseAt(cacc, ijk.asVec3d(), invFactor) >= 0.f;
        }
    }
    {
        auto it = fine.tree().cbeginValueAll();
        it.setMaxDepth(openvdb::FloatTree::ValueAllCIter::LEAF_DEPTH - 1);
        for (; it; ++it) {
            if (!(*it <= sat)) continue;
            CoordBBox b;
            it.getBoundingBox(b);
            ++checked;
            wrong += coarseAt(cacc, (b.min().asVec3d() + b.max().asVec3d()) * 0.5, invFactor) >= 0.f;
        }
    }
    if (wrong * 100 > checked) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "far field's sign disagrees with the grid at %zu of %zu interior points", wrong,
                      checked);
        out.reason = buf;
        return out;
    }

    // The slope bound (see FarFieldBuild::slope). Queries replace a saturated voxel value v by
    // min(v, F); the pairs that changes are (band voxel, saturated neighbour) and (saturated,
    // saturated). Band voxels are taken within 3 voxels of the band's inner edge: further in,
    // a saturated neighbour is a jump the grid itself already has (e.g. across a winding-number
    // hole), which the replacement only makes steeper.
    const double h = std::cbrt(std::fabs(fine.transform().voxelVolume()));
    const float fh = float(h);
    float slope = 1.f;
    const Coord nb[6] = {Coord(1, 0, 0), Coord(-1, 0, 0), Coord(0, 1, 0), Coord(0, -1, 0), Coord(0, 0, 1), Coord(0, 0, -1)};
    for (auto it = fine.cbeginValueOn(); it; ++it) {
        const float b = *it;
        if (!(b > sat && b < sat + 3.f * fh)) continue;
        const Coord ijk = it.getCoord();
        for (const Coord& dn : nb) {
            const Coord q = ijk + dn;
            const float v = facc.getValue(q);
            if (!(v <= sat)) continue;
            const float sub = std::min(v, coarseAt(cacc, q.asVec3d(), invFactor));
            slope = std::max(slope, (b - sub) / fh);
        }
    }
    const float H = float(h * out.factor);
    // Per axis F's slope is at most its largest node difference along that axis over H (it is
    // trilinear), and min(., v) does not steepen it; taken over every active coarse voxel (a
    // superset of the cells that reach below -background).
    for (auto it = coarse->cbeginValueOn(); it; ++it) {
        const Coord ijk = it.getCoord();
        for (const Coord& dn : nb) slope = std::max(slope, std::fabs(*it - cacc.getValue(ijk + dn)) / H);
    }
    out.slope = slope;
    coarse->setName(fine.getName() + ":far");
    out.grid = coarse;
    return out;
}

openvdb::FloatGrid::Ptr widenExteriorBand(const openvdb::FloatGrid& grid, int voxels)
{
    // dilateSdf sweeps the new voxels' distances but also resets the inactive values (inside
    // too) to the largest distance it found: take only the new outside voxels from it, clamped
    // to the new band, into a copy of the grid, and set the copy's outside background.
    const openvdb::FloatGrid::Ptr swept = openvdb::tools::dilateSdf(
        grid, voxels, openvdb::tools::NN_FACE_EDGE_VERTEX, 1, openvdb::tools::FastSweepingDomain::SWEEP_GREATER_THAN_ISOVALUE);
    const float width = grid.background() + float(voxels) * float(grid.voxelSize()[0]);
    // What the grid saturates to inside, as a width (a level set's inactive inside values are
    // all this one value).
    float inside = grid.background();
    for (auto it = grid.cbeginValueOff(); it; ++it)
        if (*it < 0.f) {
            inside = -*it;
            break;
        }
    openvdb::FloatGrid::Ptr out = grid.deepCopy();
    auto acc = out->getAccessor();
    const auto given = grid.getConstAccessor();
    for (auto it = swept->cbeginValueOn(); it; ++it) {
        if (!(*it > 0.f) || given.isValueOn(it.getCoord())) continue;
        acc.setValueOn(it.getCoord(), std::min(*it, width));
    }
    openvdb::tools::changeAsymmetricLevelSetBackground(out->tree(), width, -inside);
    return out;
}

} // namespace sdfcloth::detail
