#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/rounding.h>

#include "far_field.h"
#include "value_floor.h"

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/OpenToNanoVDB.h>
#include <openvdb/tools/Count.h>

#include <tbb/blocked_range.h>
#include <tbb/collaborative_call_once.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <type_traits>

namespace sdfcloth {
namespace {

// Both read paths expose the same two operations to the interpolation kernels:
//   leafValues(i,j,k) -> the 512 values of the leaf holding (i,j,k), or nullptr for a tile
//                        (cached: see below);
//   probe(i,j,k)      -> the same, uncached, for stencils that straddle leaves.
// A one-entry cache of the last 8^3 block makes coherent queries skip the tree entirely.
constexpr int kLeafMask = ~7;

#define SDFCLOTH_INLINE inline __attribute__((always_inline))

/// Index boxes of at most this many voxels per axis that the value floor cannot clear are read
/// voxel by voxel (wsBoxFloor): 4^3, the stencil of a part a voxel or two wide.
constexpr int kExactBoxSide = 4;

constexpr const char* kFarNotYet = "not built yet: built on the first query deeper than the band";

struct NanoSource {
    using Acc = nanovdb::FloatGrid::AccessorType;
    explicit NanoSource(const nanovdb::FloatGrid& g) : acc(g.getAccessor()) {}

    SDFCLOTH_INLINE const float* leafValues(int i, int j, int k, float* tileValue)
    {
        const int oi = i & kLeafMask, oj = j & kLeafMask, ok = k & kLeafMask;
        if (oi != ci || oj != cj || ok != ck || !cacheValid) {
            const nanovdb::Coord ijk(i, j, k);
            const auto* leaf = acc.probeLeaf(ijk);
            cachedLeaf = leaf ? leaf->data()->mValues : nullptr;
            cachedTile = leaf ? 0.f : acc.getValue(ijk);
            ci = oi, cj = oj, ck = ok;
            cacheValid = true;
        }
        *tileValue = cachedTile;
        return cachedLeaf;
    }
    /// The values of the leaf holding (i,j,k), or nullptr and its tile value in *tile.
    const float* probe(int i, int j, int k, float* tile)
    {
        const nanovdb::Coord ijk(i, j, k);
        const auto* leaf = acc.probeLeaf(ijk);
        *tile = leaf ? 0.f : acc.getValue(ijk);
        return leaf ? leaf->data()->mValues : nullptr;
    }

    Acc acc;
    const float* cachedLeaf = nullptr;
    float cachedTile = 0.f;
    int ci = 0, cj = 0, ck = 0;
    bool cacheValid = false;
};

struct OpenSource {
    // Unregistered: a registered accessor inserts itself into the tree's registry (a heap
    // allocation and a lock) on every construction, and one is built per single query. The
    // tree is never modified while a VdbSdf reads it.
    using Acc = openvdb::FloatGrid::ConstUnsafeAccessor;
    explicit OpenSource(const openvdb::FloatGrid& g) : acc(g.getConstUnsafeAccessor()) {}

    SDFCLOTH_INLINE const float* leafValues(int i, int j, int k, float* tileValue)
    {
        const int oi = i & kLeafMask, oj = j & kLeafMask, ok = k & kLeafMask;
        if (oi != ci || oj != cj || ok != ck || !cacheValid) {
            const openvdb::Coord ijk(i, j, k);
            const auto* leaf = acc.probeConstLeaf(ijk);
            cachedLeaf = leaf ? leaf->buffer().data() : nullptr;
            cachedTile = leaf ? 0.f : acc.getValue(ijk);
            ci = oi, cj = oj, ck = ok;
            cacheValid = true;
        }
        *tileValue = cachedTile;
        return cachedLeaf;
    }
    /// The values of the leaf holding (i,j,k), or nullptr and its tile value in *tile.
    const float* probe(int i, int j, int k, float* tile)
    {
        const openvdb::Coord ijk(i, j, k);
        const auto* leaf = acc.probeConstLeaf(ijk);
        *tile = leaf ? 0.f : acc.getValue(ijk);
        return leaf ? leaf->buffer().data() : nullptr;
    }

    Acc acc;
    const float* cachedLeaf = nullptr;
    float cachedTile = 0.f;
    int ci = 0, cj = 0, ck = 0;
    bool cacheValid = false;
};

inline int leafOffset(int i, int j, int k) { return ((i & 7) << 6) | ((j & 7) << 3) | (k & 7); }

/// No far field: the kernels compile to what they were without one.
struct NoFar {};

/// The far field, built on the first query that reads a saturated voxel (a scene pays
/// only for what it uses; most never go deeper than the band). The build runs once, under
/// tbb::collaborative_call_once: threads arriving meanwhile join its parallel work instead of
/// blocking, and it runs isolated, so a worker waiting inside it never steals an outer query
/// task that would re-enter the once-init. Everything but `once` and `done` is written by the
/// build only and read after `done` (acquire).
struct LazyFarField {
    const openvdb::FloatGrid* fine = nullptr;
    std::size_t maxVoxels = 0;
    bool nanoPath = false;
    double fineVoxelSize = 0.0;
    /// On load: true when the scan found a closed interior that saturates (a build may succeed).
    bool pending = false;
    float sat = 0.f; ///< the scan's saturated value (what the build would find too)

    tbb::collaborative_once_flag once;
    std::atomic<bool> done{false};
    openvdb::FloatGrid::Ptr grid;
    nanovdb::GridHandle<nanovdb::HostBuffer> nanoHandle;
    const nanovdb::FloatGrid* nano = nullptr;
    VdbFarFieldInfo info; ///< final once done; before that, the scan's (built false)

    bool built() const { return done.load(std::memory_order_acquire) && info.built; }
    void ensure()
    {
        if (done.load(std::memory_order_acquire)) return;
        tbb::collaborative_call_once(once, [this] {
            build();
            done.store(true, std::memory_order_release);
        });
    }
    void build()
    {
        const auto t0 = std::chrono::steady_clock::now();
        detail::FarFieldBuild far = detail::buildFarField(*fine, maxVoxels);
        VdbFarFieldInfo out;
        out.saturatedValue = far.saturatedValue;
        if (far.grid && nanoPath) {
            nanoHandle = nanovdb::openToNanoVDB(*far.grid, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Disable);
            nano = nanoHandle.grid<float>();
            // Not thrown: a query is no place to fail; the grid reads as without a far field.
            if (!nano) far.reason = "NanoVDB conversion of the far field failed";
        }
        if (!far.reason.empty() || !far.grid) {
            out.note = far.reason.empty() ? "build produced no grid" : far.reason;
        } else {
            out.built = true;
            out.factor = far.factor;
            out.voxelSize = fineVoxelSize * far.factor;
            out.activeVoxels = far.grid->activeVoxelCount();
            out.slope = far.slope;
            out.memoryBytes = far.grid->memUsage() + (nano ? nanoHandle.size() : 0);
            grid = far.grid;
        }
        out.attempted = true;
        out.buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        info = out;
    }
};

template <typename Src, typename FarT>
SDFCLOTH_INLINE float trilinear(Src& src, float x, float y, float z, float* g, FarT* far);

/// The far field as the kernels read it: a source over the coarse grid, whose index is the
/// fine index / factor, made on the first read of a saturated value (which builds the field
/// if no query has yet). ready() is false where the build found no far field: the values are
/// then read as without one.
template <typename Src>
struct Far {
    LazyFarField* lazy;
    float sat; ///< the fine grid's inside saturation value: a read value <= this is replaced
    float inv = 0.f; ///< 1 / factor
    std::optional<Src> src;
    int state = 0; ///< 0 not looked at yet, 1 ready, 2 no far field

    Far(LazyFarField* l, float saturated) : lazy(l), sat(saturated) {}

    __attribute__((noinline)) bool prepare()
    {
        lazy->ensure();
        if (!lazy->info.built) return (state = 2), false;
        if constexpr (std::is_same_v<Src, NanoSource>) src.emplace(*lazy->nano);
        else src.emplace(*lazy->grid);
        inv = 1.f / float(lazy->info.factor);
        return (state = 1), true;
    }
    bool ready() { return state == 1 || (state == 0 && prepare()); }
    /// F at the centre of fine voxel (i, j, k); after ready(). Out of line: only deep queries
    /// call it.
    __attribute__((noinline)) float at(int i, int j, int k)
    {
        return trilinear(*src, float(i) * inv, float(j) * inv, float(k) * inv, nullptr, static_cast<NoFar*>(nullptr));
    }
};

/// Replaces each saturated value v[m] read at fine voxel base + offset(m) by min(v[m], F there):
/// a function of the voxel alone, so the interpolant over the replaced values is continuous
/// (and C1 for the B-spline) across cells, whichever cell reads the voxel.
template <typename FarT, int N, typename Offset>
SDFCLOTH_INLINE void replaceSaturated(FarT* far, float (&v)[N], Offset&& offset)
{
    if constexpr (!std::is_same_v<FarT, NoFar>) {
        // Cheap test first: in the band no value read is saturated (one min per value).
        float mn = v[0];
        for (int m = 1; m < N; ++m) mn = v[m] < mn ? v[m] : mn; // minss (std::fmin would handle NaN)
        if (__builtin_expect(mn <= far->sat, 0) && far->ready()) {
            for (int m = 0; m < N; ++m) {
                if (v[m] <= far->sat) {
                    int a, b, c;
                    offset(m, &a, &b, &c);
                    v[m] = std::fmin(v[m], far->at(a, b, c));
                }
            }
        }
    }
}

/// A kernel's whole stencil lies in one tile: the field is flat there (phi = the tile's value,
/// gradient 0) unless it is an interior tile that a far field answers instead.
template <typename FarT>
SDFCLOTH_INLINE bool flatTile(float tile, FarT* far)
{
    if constexpr (std::is_same_v<FarT, NoFar>) return true;
    else return !(tile <= far->sat) || !far->ready();
}

/// The W^3 voxels from (i0, j0, k0), row-major into v[W W a + W b + c] (a, b, c the offsets
/// along i, j, k), for a stencil that straddles 8^3 blocks: W <= 8, so each axis spans at most
/// two, and the 2, 4 or 8 blocks are each looked up once, then read from their leaf or tile.
template <int W, typename Src>
SDFCLOTH_INLINE void readStraddling(Src& src, int i0, int j0, int k0, float* v)
{
    static_assert(W >= 1 && W <= 8, "a stencil wider than a block spans more than two per axis");
    const int bi = i0 >> 3, bj = j0 >> 3, bk = k0 >> 3;
    const int ei = ((i0 + W - 1) >> 3) != bi, ej = ((j0 + W - 1) >> 3) != bj, ek = ((k0 + W - 1) >> 3) != bk;
    const float* block[8];
    float tile[8];
    for (int m = 0; m < 8; ++m) {
        const int di = m >> 2, dj = (m >> 1) & 1, dk = m & 1;
        if ((di > ei) | (dj > ej) | (dk > ek)) continue;
        // Multiplied, not shifted: a left shift of a negative index is undefined in C++17.
        block[m] = src.probe((bi + di) * 8, (bj + dj) * 8, (bk + dk) * 8, &tile[m]);
    }
    for (int a = 0; a < W; ++a) {
        const int i = i0 + a, di = (i >> 3) - bi;
        for (int b = 0; b < W; ++b) {
            const int j = j0 + b, dj = (j >> 3) - bj;
            for (int c = 0; c < W; ++c) {
                const int k = k0 + c, m = (di << 2) | (dj << 1) | ((k >> 3) - bk);
                v[W * W * a + W * b + c] = block[m] ? block[m][leafOffset(i, j, k)] : tile[m];
            }
        }
    }
}

/// Trilinear value and index-space gradient at index point x.
template <typename Src, typename FarT>
SDFCLOTH_INLINE float trilinear(Src& src, float x, float y, float z, float* g /* 3 or null */, FarT* far)
{
    const float fx = floorExact(x), fy = floorExact(y), fz = floorExact(z);
    const int i = int(fx), j = int(fy), k = int(fz);
    const float tx = x - fx, ty = y - fy, tz = z - fz;
    float v[8]; // v[(di<<2)|(dj<<1)|dk]
    const int ei = (i & 7) == 7, ej = (j & 7) == 7, ek = (k & 7) == 7;
    if (!(ei | ej | ek)) {
        // 2x2x2 inside one 8^3 block (~67% of random points, most coherent ones): either all
        // in one leaf or all in one tile.
        float tile;
        if (const float* d = src.leafValues(i, j, k, &tile)) {
            const int b = leafOffset(i, j, k);
            v[0] = d[b], v[1] = d[b + 1], v[2] = d[b + 8], v[3] = d[b + 9];
            v[4] = d[b + 64], v[5] = d[b + 65], v[6] = d[b + 72], v[7] = d[b + 73];
        } else {
            if (flatTile(tile, far)) {
                if (g) g[0] = g[1] = g[2] = 0.f;
                return tile;
            }
            for (float& e : v) e = tile; // an interior tile: every value read is saturated
        }
    } else {
        readStraddling<2>(src, i, j, k, v); // v[(di<<2)|(dj<<1)|dk], as above
    }
    replaceSaturated(far, v, [&](int m, int* a, int* b, int* c) { *a = i + (m >> 2), *b = j + ((m >> 1) & 1), *c = k + (m & 1); });
    // Interpolate along z, then y, then x.
    const float a00 = v[0] + tz * (v[1] - v[0]), a01 = v[2] + tz * (v[3] - v[2]);
    const float a10 = v[4] + tz * (v[5] - v[4]), a11 = v[6] + tz * (v[7] - v[6]);
    const float b0 = a00 + ty * (a01 - a00), b1 = a10 + ty * (a11 - a10);
    if (g) {
        // d/dz: lerp over x,y of the z-differences; d/dy: lerp over x of y-differences; d/dx.
        const float dz00 = v[1] - v[0], dz01 = v[3] - v[2], dz10 = v[5] - v[4], dz11 = v[7] - v[6];
        const float dz0 = dz00 + ty * (dz01 - dz00), dz1 = dz10 + ty * (dz11 - dz10);
        g[2] = dz0 + tx * (dz1 - dz0);
        const float dy0 = a01 - a00, dy1 = a11 - a10;
        g[1] = dy0 + tx * (dy1 - dy0);
        g[0] = b1 - b0;
    }
    return b0 + tx * (b1 - b0);
}

inline void bsplineWeights(float t, float w[3], float dw[3])
{
    // Uniform quadratic B-spline around the nearest node, t in [-0.5, 0.5].
    const float a = 0.5f - t, b = 0.5f + t;
    w[0] = 0.5f * a * a, w[1] = 0.75f - t * t, w[2] = 0.5f * b * b;
    dw[0] = -a, dw[1] = -2.f * t, dw[2] = b;
}

/// Triquadratic B-spline value and index-space gradient at index point x.
template <typename Src, typename FarT>
SDFCLOTH_INLINE float triquadratic(Src& src, float x, float y, float z, float* g, FarT* far)
{
    const float rx = nearbyintExact(x), ry = nearbyintExact(y), rz = nearbyintExact(z);
    const int i = int(rx), j = int(ry), k = int(rz);
    float wx[3], wy[3], wz[3], dx[3], dy[3], dz[3];
    bsplineWeights(x - rx, wx, dx);
    bsplineWeights(y - ry, wy, dy);
    bsplineWeights(z - rz, wz, dz);
    float v[27]; // v[9a + 3b + c] at (i+a-1, j+b-1, k+c-1)
    const auto inner = [](int c) { const int m = c & 7; return m >= 1 && m <= 6; };
    float tile;
    const float* d = nullptr;
    bool filled = false;
    if (inner(i) && inner(j) && inner(k) && (d = src.leafValues(i, j, k, &tile)) == nullptr) {
        if (flatTile(tile, far)) {
            if (g) g[0] = g[1] = g[2] = 0.f;
            return tile;
        }
        for (float& e : v) e = tile; // an interior tile: every value read is saturated
        filled = true;
    }
    if (filled) {
    } else if (d) {
        const int b = leafOffset(i - 1, j - 1, k - 1);
        for (int a = 0; a < 3; ++a)
            for (int bb = 0; bb < 3; ++bb)
                for (int c = 0; c < 3; ++c) v[9 * a + 3 * bb + c] = d[b + 64 * a + 8 * bb + c];
    } else {
        readStraddling<3>(src, i - 1, j - 1, k - 1, v);
    }
    replaceSaturated(far, v, [&](int m, int* a, int* b, int* c) { *a = i + m / 9 - 1, *b = j + (m / 3) % 3 - 1, *c = k + m % 3 - 1; });
    float val = 0.f, gx = 0.f, gy = 0.f, gz = 0.f;
    for (int a = 0; a < 3; ++a) {
        float sv = 0.f, sdy = 0.f, sdz = 0.f;
        for (int bb = 0; bb < 3; ++bb) {
            const float* row = v + 9 * a + 3 * bb;
            const float r = wz[0] * row[0] + wz[1] * row[1] + wz[2] * row[2];
            const float rdz = dz[0] * row[0] + dz[1] * row[1] + dz[2] * row[2];
            sv += wy[bb] * r;
            sdy += dy[bb] * r;
            sdz += wy[bb] * rdz;
        }
        val += wx[a] * sv;
        gx += dx[a] * sv;
        gy += wx[a] * sdy;
        gz += wx[a] * sdz;
    }
    if (g) g[0] = gx, g[1] = gy, g[2] = gz;
    return val;
}

} // namespace

struct VdbSdf::Impl {
    openvdb::FloatGrid::ConstPtr grid;
    VdbSdfSettings settings;
    nanovdb::GridHandle<nanovdb::HostBuffer> nanoHandle;
    const nanovdb::FloatGrid* nano = nullptr;
    // World -> index: idx = M (p - t); world gradient = M^T g_idx.
    float m[9];
    float t[3];
    bool axisAligned = false; // M diagonal: skip 6 multiplies per query
    double voxelSize = 0.0;
    BBox3f bounds;

    /// The batched loop, specialised on everything that is fixed for a whole batch, with the
    /// transform in locals and restrict outputs (stores cannot alias it): ~1.2x over calling
    /// sampleOne() per point (bench_sdf_query).
    template <SdfInterpolation Interp, bool AxisAligned, bool WantPhi, bool WantGrad, typename Src, typename FarT>
    void sampleRangeT(Src& src, FarT* far, const Vec3f* __restrict points, std::size_t b, std::size_t e,
                      float* __restrict phi, Vec3f* __restrict grad) const
    {
        float lm[9], lt[3];
        for (int n = 0; n < 9; ++n) lm[n] = m[n];
        for (int n = 0; n < 3; ++n) lt[n] = t[n];
        constexpr float kFar = float(1 << 30);
        for (std::size_t i = b; i != e; ++i) {
            const float px = points[i].x - lt[0], py = points[i].y - lt[1], pz = points[i].z - lt[2];
            float x, y, z;
            if (AxisAligned) {
                x = lm[0] * px, y = lm[4] * py, z = lm[8] * pz;
            } else {
                x = lm[0] * px + lm[1] * py + lm[2] * pz;
                y = lm[3] * px + lm[4] * py + lm[5] * pz;
                z = lm[6] * px + lm[7] * py + lm[8] * pz;
            }
            // fmin(fmax(x, -kFar), kFar) as compares (maxss/minss, not libm calls): the same
            // bits for every input, NaN included (it maps to -kFar both ways).
            x = x > -kFar ? x : -kFar, x = x < kFar ? x : kFar;
            y = y > -kFar ? y : -kFar, y = y < kFar ? y : kFar;
            z = z > -kFar ? z : -kFar, z = z < kFar ? z : kFar;
            float g[3];
            const float v = Interp == SdfInterpolation::Trilinear ? trilinear(src, x, y, z, WantGrad ? g : nullptr, far)
                                                                  : triquadratic(src, x, y, z, WantGrad ? g : nullptr, far);
            if (WantPhi) phi[i] = v;
            if (WantGrad) {
                if (AxisAligned) {
                    grad[i] = Vec3f(lm[0] * g[0], lm[4] * g[1], lm[8] * g[2]);
                } else {
                    grad[i] = Vec3f(lm[0] * g[0] + lm[3] * g[1] + lm[6] * g[2], lm[1] * g[0] + lm[4] * g[1] + lm[7] * g[2],
                                    lm[2] * g[0] + lm[5] * g[1] + lm[8] * g[2]);
                }
            }
        }
    }

    template <SdfInterpolation Interp, bool AxisAligned, typename Src, typename FarT>
    void sampleRangeOutputs(Src& src, FarT* far, const Vec3f* points, std::size_t b, std::size_t e, float* phi,
                            Vec3f* grad) const
    {
        if (phi && grad) sampleRangeT<Interp, AxisAligned, true, true>(src, far, points, b, e, phi, grad);
        else if (phi) sampleRangeT<Interp, AxisAligned, true, false>(src, far, points, b, e, phi, grad);
        else if (grad) sampleRangeT<Interp, AxisAligned, false, true>(src, far, points, b, e, phi, grad);
    }

    template <typename Src, typename FarT>
    void sampleRange(Src& src, FarT* far, const Vec3f* points, std::size_t b, std::size_t e, float* phi,
                     Vec3f* grad) const
    {
        constexpr auto kLin = SdfInterpolation::Trilinear;
        constexpr auto kQuad = SdfInterpolation::TriquadraticBSpline;
        if (settings.interpolation == kLin) {
            if (axisAligned) sampleRangeOutputs<kLin, true>(src, far, points, b, e, phi, grad);
            else sampleRangeOutputs<kLin, false>(src, far, points, b, e, phi, grad);
        } else {
            if (axisAligned) sampleRangeOutputs<kQuad, true>(src, far, points, b, e, phi, grad);
            else sampleRangeOutputs<kQuad, false>(src, far, points, b, e, phi, grad);
        }
    }

    template <typename Src, typename FarT>
    float sampleOne(Src& src, FarT* far, const Vec3f& p, Vec3f* grad) const
    {
        float v;
        sampleRange(src, far, &p, 0, 1, &v, grad);
        return v;
    }

    /// Calls f(source, far) with the read path's sources: far is a Far<Source>* over the far
    /// field, or a null NoFar* without one (the kernels then compile without it).
    template <typename F>
    auto withSource(F&& f) const
    {
        const bool useFar = readsFar();
        if (nano) {
            NanoSource src(*nano);
            if (useFar) {
                Far<NanoSource> lazy{&far, far.sat};
                return f(src, &lazy);
            }
            return f(src, static_cast<NoFar*>(nullptr));
        }
        OpenSource src(*grid);
        if (useFar) {
            Far<OpenSource> lazy{&far, far.sat};
            return f(src, &lazy);
        }
        return f(src, static_cast<NoFar*>(nullptr));
    }

    /// With a far field that may still come (pending, or built), the kernels read through
    /// Far; once a build found none (or there never could be one), they compile without.
    bool readsFar() const
    {
        return far.pending && (!far.done.load(std::memory_order_acquire) || far.info.built);
    }

    /// VdbSdf::reader(): one source (and far-field source) kept across queries, so their
    /// accessor caches and the last-leaf cache carry over from one query to the next.
    template <typename Src, bool WithFar>
    struct Reader final : SdfReader {
        template <typename Grid>
        Reader(const Impl& impl, const Grid& g) : d(impl), src(g), farSrc(&impl.far, impl.far.sat) {}
        float wsValue(const Vec3f& p) override { return query(p, nullptr); }
        float wsValueAndGradient(const Vec3f& p, Vec3f* grad) override { return query(p, grad); }
        float query(const Vec3f& p, Vec3f* grad)
        {
            if constexpr (WithFar) return d.sampleOne(src, &farSrc, p, grad);
            else return d.sampleOne(src, static_cast<NoFar*>(nullptr), p, grad);
        }
        const Impl& d;
        Src src;
        Far<Src> farSrc; ///< unused without a far field
    };

    // The far field (VdbSdfSettings::farField), built lazily: the coarse grid, and its NanoVDB
    // copy on that read path. Mutable: built from const queries, once.
    mutable LazyFarField far;
    // The least voxel values per cell and block (wsBoxFloor).
    detail::ValueFloor floor;
    float bakedBackground = 0.f; ///< before VdbSdfSettings::minExteriorBandM widened the band
    std::string widenNote;       ///< for describe(): how the band was widened, or why not
};

namespace {
/// The value floor's dense cell box holds at most this many 8^3 cells (8 bytes each): 64 MB,
/// a 2048^3 index box. Larger (a grid with tiles far from its band) gets none.
constexpr std::size_t kFloorMaxCells = std::size_t(1) << 23;
/// The most voxels a band is widened by (VdbSdfSettings::minExteriorBandM): a contact margin
/// of many voxels would otherwise sweep, and hold, a band of that width.
constexpr int kMaxWidenVoxels = 32;
} // namespace

VdbSdf::VdbSdf(openvdb::FloatGrid::ConstPtr grid, const VdbSdfSettings& settings)
    : mImpl(std::make_unique<Impl>())
{
    if (!grid) throw ValueError("VdbSdf: null grid");
    const openvdb::math::Transform& xf = grid->transform();
    if (!xf.isLinear()) {
        throw ValueError("VdbSdf: grid '" + grid->getName() +
                         "' has a non-linear (frustum) transform; only affine transforms are supported");
    }
    // Extract the affine index->world map from the transform itself (convention-free), invert.
    const openvdb::Vec3d o = xf.indexToWorld(openvdb::Vec3d(0, 0, 0));
    double a[9]; // columns: world image of index axes
    for (int c = 0; c < 3; ++c) {
        openvdb::Vec3d e(0, 0, 0);
        e[c] = 1.0;
        const openvdb::Vec3d w = xf.indexToWorld(e) - o;
        for (int r = 0; r < 3; ++r) a[3 * r + c] = w[r];
    }
    const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                       a[2] * (a[3] * a[7] - a[4] * a[6]);
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) {
        throw ValueError("VdbSdf: grid '" + grid->getName() + "' has a singular transform");
    }
    const double inv[9] = {(a[4] * a[8] - a[5] * a[7]) / det, (a[2] * a[7] - a[1] * a[8]) / det,
                           (a[1] * a[5] - a[2] * a[4]) / det, (a[5] * a[6] - a[3] * a[8]) / det,
                           (a[0] * a[8] - a[2] * a[6]) / det, (a[2] * a[3] - a[0] * a[5]) / det,
                           (a[3] * a[7] - a[4] * a[6]) / det, (a[1] * a[6] - a[0] * a[7]) / det,
                           (a[0] * a[4] - a[1] * a[3]) / det};
    // A level set's values are distances whichever way they are read, and its band is so many
    // voxels: both need cubic voxels, the index axes' world images orthogonal and of one length
    // (OpenVDB's own level-set check asks the same; Transform::hasUniformScale is not used: it
    // calls a rotated 1 cm grid non-uniform).
    const double cubeSide = std::cbrt(std::fabs(det)); // the voxel's edge, m
    {
        const double h = cubeSide;
        double worst = 0.0;
        for (int c = 0; c < 3; ++c) {
            for (int k = c; k < 3; ++k) {
                const double dot = a[c] * a[k] + a[3 + c] * a[3 + k] + a[6 + c] * a[6 + k];
                worst = std::max(worst, std::fabs(dot - (c == k ? h * h : 0.0)) / (h * h));
            }
        }
        if (!(worst <= 1e-6)) {
            const openvdb::Vec3d vs = xf.voxelSize();
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "' has voxels of %g x %g x %g m%s, not cubic: a level set needs cubic voxels (resample it "
                          "to one voxel size, or bake the mesh again)",
                          vs[0], vs[1], vs[2], vs[0] == vs[1] && vs[1] == vs[2] ? " (sheared)" : "");
            throw ValueError("VdbSdf: grid '" + grid->getName() + buf);
        }
    }
    // Make delayed-loaded leaf buffers resident once, so queries never touch the file.
    grid->tree().readNonresidentBuffers();

    // Refuse non-finite voxels up front: every query result is then finite for finite input.
    std::size_t nonFinite = 0;
    for (auto it = grid->cbeginValueAll(); it; ++it) {
        if (!std::isfinite(*it)) ++nonFinite;
    }
    if (!std::isfinite(grid->background()) || nonFinite > 0) {
        throw ValueError("VdbSdf: grid '" + grid->getName() + "' has " + std::to_string(nonFinite) +
                         " non-finite values");
    }

    Impl& d = *mImpl;
    d.bakedBackground = grid->background();
    // xf is the given grid's: it stays alive while the constructor reads it.
    const openvdb::FloatGrid::ConstPtr given = grid;
    if (settings.minExteriorBandM > 0.0) {
        const double h = xf.voxelSize()[0];
        const double reach = settings.minExteriorBandM + 0.5 * h;
        if (double(grid->background()) < reach) {
            const double wanted = std::ceil((reach - double(grid->background())) / h);
            const int voxels = int(std::min(wanted, double(kMaxWidenVoxels)));
            grid = detail::widenExteriorBand(*grid, voxels);
            char buf[160];
            std::snprintf(buf, sizeof buf, ", exterior band widened from %g m to %g m%s", double(d.bakedBackground),
                          double(grid->background()),
                          wanted > kMaxWidenVoxels ? " (by the most it may be widened; short of the reach asked for)" : "");
            d.widenNote = buf;
        }
    }
    d.grid = grid;
    d.settings = settings;

    for (int n = 0; n < 9; ++n) d.m[n] = float(inv[n]);
    for (int n = 0; n < 3; ++n) d.t[n] = float(o[n]);
    d.axisAligned = inv[1] == 0 && inv[2] == 0 && inv[3] == 0 && inv[5] == 0 && inv[6] == 0 && inv[7] == 0;
    d.voxelSize = cubeSide;

    const openvdb::CoordBBox ib = grid->evalActiveVoxelBoundingBox();
    if (!ib.empty()) {
        for (int c = 0; c < 8; ++c) {
            const openvdb::Vec3d corner((c & 4) ? ib.max().x() + 0.5 : ib.min().x() - 0.5,
                                        (c & 2) ? ib.max().y() + 0.5 : ib.min().y() - 0.5,
                                        (c & 1) ? ib.max().z() + 0.5 : ib.min().z() - 0.5);
            const openvdb::Vec3d w = xf.indexToWorld(corner);
            d.bounds.expand(Vec3f(float(w.x()), float(w.y()), float(w.z())));
        }
    }

    d.floor = detail::ValueFloor(*grid, kFloorMaxCells);

    if (settings.readPath == VdbReadPath::NanoVdb) {
        d.nanoHandle = nanovdb::openToNanoVDB(*grid, nanovdb::StatsMode::BBox, nanovdb::ChecksumMode::Disable);
        d.nano = d.nanoHandle.grid<float>();
        if (!d.nano) throw ValueError("VdbSdf: NanoVDB conversion of grid '" + grid->getName() + "' failed");
    }

    LazyFarField& f = d.far;
    f.fine = grid.get();
    f.maxVoxels = settings.farFieldMaxVoxels;
    f.nanoPath = settings.readPath == VdbReadPath::NanoVdb;
    f.fineVoxelSize = d.voxelSize;
    if (!settings.farField) {
        f.info.note = "off";
        f.done.store(true, std::memory_order_release);
        return;
    }
    // Only the scan on load (one pass over the leaves, like the finiteness check above): it
    // says which values the far field would replace, or why there can be none. The mesh and
    // rebuild wait for the first query that reads such a value.
    const detail::FarFieldScan scan = detail::scanFarField(*grid);
    f.sat = scan.saturatedValue;
    f.info.saturatedValue = scan.saturatedValue;
    if (!scan.reason.empty()) {
        f.info.note = scan.reason;
        f.done.store(true, std::memory_order_release);
        return;
    }
    f.pending = true;
    f.info.note = kFarNotYet;
}

float leastActiveValue(const openvdb::FloatGrid& grid)
{
    if (grid.activeVoxelCount() == 0) return std::numeric_limits<float>::infinity();
    return openvdb::tools::minMax(grid.tree()).min();
}

std::string levelSetMeaningProblem(const openvdb::FloatGrid& grid)
{
    const auto fmt = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        return std::string(buf);
    };
    if (grid.activeVoxelCount() == 0) return "has no active voxels: the collider would be nowhere";
    const float background = grid.background();
    if (!(background > 0.f)) {
        return "has background " + fmt(background) +
               ": a level set is positive outside, so its sign is inverted (negate its values, or rebake it with sdfbake)";
    }
    const float least = leastActiveValue(grid);
    if (!(least < 0.f)) {
        return "has no value below 0 (least " + fmt(least) +
               "): an unsigned distance field, with no inside for the cloth to stay out of (bake it with sdfbake, "
               "which signs open meshes too)";
    }
    return {};
}

VdbSdf::~VdbSdf() = default;

bool VdbSdf::farFieldBuilt() const { return mImpl->far.built(); }

VdbFarFieldInfo VdbSdf::farField() const
{
    const LazyFarField& f = mImpl->far;
    if (f.done.load(std::memory_order_acquire)) return f.info;
    VdbFarFieldInfo pending; // the build may be running: report the load-time facts only
    pending.saturatedValue = f.sat;
    pending.note = kFarNotYet;
    return pending;
}

VdbFarFieldInfo VdbSdf::prepareFarField() const
{
    if (mImpl->far.pending) mImpl->far.ensure();
    return farField();
}

float VdbSdf::wsValue(const Vec3f& p) const
{
    return mImpl->withSource([&](auto& src, auto* far) { return mImpl->sampleOne(src, far, p, nullptr); });
}

float VdbSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    return mImpl->withSource([&](auto& src, auto* far) { return mImpl->sampleOne(src, far, p, grad); });
}

std::unique_ptr<SdfReader> VdbSdf::reader() const
{
    const Impl& d = *mImpl;
    const bool useFar = d.readsFar();
    if (d.nano) {
        if (useFar) return std::make_unique<Impl::Reader<NanoSource, true>>(d, *d.nano);
        return std::make_unique<Impl::Reader<NanoSource, false>>(d, *d.nano);
    }
    if (useFar) return std::make_unique<Impl::Reader<OpenSource, true>>(d, *d.grid);
    return std::make_unique<Impl::Reader<OpenSource, false>>(d, *d.grid);
}

void VdbSdf::wsSample(const Vec3f* points, std::size_t n, float* phi, Vec3f* grad) const
{
    const Impl& d = *mImpl;
    constexpr std::size_t kSerialBelow = 2048;
    if (n < kSerialBelow) {
        d.withSource([&](auto& src, auto* far) { d.sampleRange(src, far, points, 0, n, phi, grad); return 0; });
        return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          d.withSource([&](auto& src, auto* far) {
                              d.sampleRange(src, far, points, r.begin(), r.end(), phi, grad);
                              return 0;
                          });
                      });
}

float VdbSdf::wsBoxFloor(const BBox3f& wsBox, float level) const
{
    constexpr float kNone = -std::numeric_limits<float>::infinity();
    const Impl& d = *mImpl;
    if (d.floor.empty() || !(wsBox.min.x <= wsBox.max.x && wsBox.min.y <= wsBox.max.y && wsBox.min.z <= wsBox.max.z))
        return kNone;
    // The far field lowers values at or below the saturation value: a level there is unsafe.
    if (d.far.pending && !(level > d.far.sat)) return kNone;
    // The index box of the world box (an affine map: centre mapped, half-extent through |M|),
    // then every voxel the kernel reads for a point in it: trilinear floor(x) and floor(x) + 1,
    // the B-spline nearbyint(x) - 1 .. nearbyint(x) + 1. No wider: one
    // voxel more on each side turns the box of a 5-voxel element into one 40% larger per axis,
    // and near the surface that is the difference between culled and searched.
    const float cw[3] = {0.5f * (wsBox.min.x + wsBox.max.x) - d.t[0], 0.5f * (wsBox.min.y + wsBox.max.y) - d.t[1],
                         0.5f * (wsBox.min.z + wsBox.max.z) - d.t[2]};
    const float ew[3] = {0.5f * (wsBox.max.x - wsBox.min.x), 0.5f * (wsBox.max.y - wsBox.min.y),
                         0.5f * (wsBox.max.z - wsBox.min.z)};
    constexpr float kFar = float(1 << 28);
    int lo[3], hi[3];
    float ls[3], us[3]; // the index box itself
    for (int a = 0; a < 3; ++a) {
        const float* m = d.m + 3 * a;
        const float c = m[0] * cw[0] + m[1] * cw[1] + m[2] * cw[2];
        // Widened against the round-off of this map and of the kernels' own, which is a few
        // ulps of what they sum and subtract (a rotated map's terms and the coordinates of the
        // box, the point and t can be far larger than the index itself): 1e-6 of those
        // magnitudes, and 1e-5 of the half-extent. The box then holds every index a point of
        // the world box can map to.
        const float terms = std::fabs(m[0]) * (std::fabs(cw[0]) + std::fabs(d.t[0]) + std::fabs(wsBox.max.x) + std::fabs(wsBox.min.x)) +
                            std::fabs(m[1]) * (std::fabs(cw[1]) + std::fabs(d.t[1]) + std::fabs(wsBox.max.y) + std::fabs(wsBox.min.y)) +
                            std::fabs(m[2]) * (std::fabs(cw[2]) + std::fabs(d.t[2]) + std::fabs(wsBox.max.z) + std::fabs(wsBox.min.z));
        const float e = (std::fabs(m[0]) * ew[0] + std::fabs(m[1]) * ew[1] + std::fabs(m[2]) * ew[2]) * 1.00001f +
                        1e-4f + 1e-6f * (terms + std::fabs(m[0] * ew[0]) + std::fabs(m[1] * ew[1]) + std::fabs(m[2] * ew[2]));
        const float l = c - e, u = c + e;
        if (!(l > -kFar && u < kFar)) return kNone; // NaN, or beyond the index range
        ls[a] = l, us[a] = u;
        if (d.settings.interpolation == SdfInterpolation::Trilinear) {
            lo[a] = int(floorExact(l));
            hi[a] = int(floorExact(u)) + 1;
        } else {
            lo[a] = int(nearbyintExact(l)) - 1; // the kernel's own rounding (monotone)
            hi[a] = int(nearbyintExact(u)) + 1;
        }
    }
    // Padded for the round-off of the kernels' weighted sums (relative 1e-7 of values that are
    // a few voxels at most): the interpolant cannot come out below the bound returned.
    const float pad = 1e-5f * (std::fabs(level) + float(d.voxelSize));
    const float floor =
        d.floor.leastAtLeast(openvdb::Coord(lo[0], lo[1], lo[2]), openvdb::Coord(hi[0], hi[1], hi[2]), level + pad);
    if (floor >= level + pad) return floor - pad;
    // The floor holds minima of 2^3 blocks; a box of a few voxels (a small part of an element
    // near the surface) is read voxel by voxel instead. Raw values: the far field lowers only
    // values at or below its saturation value (checked below). Both read paths hold the same
    // values, so they answer alike.
    int n[3];
    for (int a = 0; a < 3; ++a) {
        n[a] = hi[a] - lo[a] + 1;
        if (n[a] > kExactBoxSide) return kNone;
    }
    float v[kExactBoxSide][kExactBoxSide][kExactBoxSide];
    // Leaf by leaf (a stencil of 4 voxels can straddle 8 leaves): one lookup per leaf.
    const auto read = [&](auto&& src) {
        for (int ci = lo[0] >> 3; ci <= hi[0] >> 3; ++ci)
            for (int cj = lo[1] >> 3; cj <= hi[1] >> 3; ++cj)
                for (int ck = lo[2] >> 3; ck <= hi[2] >> 3; ++ck) {
                    const int i0 = std::max(lo[0], ci * 8), i1 = std::min(hi[0], ci * 8 + 7);
                    const int j0 = std::max(lo[1], cj * 8), j1 = std::min(hi[1], cj * 8 + 7);
                    const int k0 = std::max(lo[2], ck * 8), k1 = std::min(hi[2], ck * 8 + 7);
                    float tile;
                    const float* leaf = src.leafValues(i0, j0, k0, &tile);
                    for (int i = i0; i <= i1; ++i)
                        for (int j = j0; j <= j1; ++j)
                            for (int k = k0; k <= k1; ++k)
                                v[i - lo[0]][j - lo[1]][k - lo[2]] = leaf ? leaf[leafOffset(i, j, k)] : tile;
                }
    };
    if (d.nano) read(NanoSource(*d.nano));
    else read(OpenSource(*d.grid));
    const auto least = [&] {
        float m = std::numeric_limits<float>::infinity();
        for (int i = 0; i < n[0]; ++i)
            for (int j = 0; j < n[1]; ++j)
                for (int k = 0; k < n[2]; ++k) m = std::min(m, v[i][j][k]);
        return m;
    };
    // A saturated inside value may read lower through the far field.
    if (d.far.pending && !(least() > d.far.sat)) return kNone;
    if (d.settings.interpolation == SdfInterpolation::Trilinear) {
        // The trilinear interpolant is multilinear in each cell, so over the part of the box in
        // a cell it is least at one of that part's corners; those corners, over all cells, are
        // the points whose coordinate on each axis is an end of the box or an integer inside
        // it. Per axis, the first and last voxel layers become the interpolant at the box's
        // ends (l lies in [lo, lo + 1), u in [hi - 1, hi)) and the layers between stay the
        // voxels; the least of the result is the least of phi over the box.
        float t0[3], t1[3];
        for (int a = 0; a < 3; ++a) t0[a] = ls[a] - float(lo[a]), t1[a] = us[a] - float(hi[a] - 1);
        // Along one axis: x(q) the q-th value, q in [0, n).
        const auto ends = [](auto&& x, int nq, float ta, float tb) {
            const float first = x(0) + (x(1) - x(0)) * ta;
            const float last = x(nq - 2) + (x(nq - 1) - x(nq - 2)) * tb;
            x(0) = first;
            x(nq - 1) = last;
        };
        for (int i = 0; i < n[0]; ++i)
            for (int j = 0; j < n[1]; ++j) ends([&](int q) -> float& { return v[i][j][q]; }, n[2], t0[2], t1[2]);
        for (int i = 0; i < n[0]; ++i)
            for (int k = 0; k < n[2]; ++k) ends([&](int q) -> float& { return v[i][q][k]; }, n[1], t0[1], t1[1]);
        for (int j = 0; j < n[1]; ++j)
            for (int k = 0; k < n[2]; ++k) ends([&](int q) -> float& { return v[q][j][k]; }, n[0], t0[0], t1[0]);
    }
    if (d.settings.interpolation == SdfInterpolation::TriquadraticBSpline) {
        // The B-spline is one tensor-product quadratic per cell [N - 1/2, N + 1/2]^3 around
        // each node N. Restricted to the box's part of a cell, per axis [a, b] in local t, the
        // quadratic has the Bezier control points f(a), f(a) + (b - a) / 2 f'(a), f(b), each a
        // combination of the cell's three voxels along the axis; the tensor-product net of
        // those over the part holds the B-spline in its convex hull. So the least control
        // point over all parts bounds it, far tighter than the least voxel: every control
        // point is a weighted mean of voxels, the stencil's outer ones only partly weighted.
        struct Row {
            int base;   // first of the three voxels, as an index into v along the axis
            float w[3]; // weights on them
        };
        Row rows[3][3 * (kExactBoxSide - 2)];
        int nr[3];
        for (int a = 0; a < 3; ++a) {
            nr[a] = 0;
            const int n0 = lo[a] + 1, n1 = hi[a] - 1; // the nodes whose cells the box meets
            for (int node = n0; node <= n1; ++node) {
                const float ta = std::max(ls[a] - float(node), -0.5f), tb = std::min(us[a] - float(node), 0.5f);
                if (ta > tb) continue;
                float wa[3], da[3], wb[3], db[3];
                bsplineWeights(ta, wa, da);
                bsplineWeights(tb, wb, db);
                const int base = node - 1 - lo[a];
                Row& r0 = rows[a][nr[a]++];
                Row& r1 = rows[a][nr[a]++];
                Row& r2 = rows[a][nr[a]++];
                r0.base = r1.base = r2.base = base;
                for (int q = 0; q < 3; ++q) {
                    r0.w[q] = wa[q];
                    r1.w[q] = wa[q] + 0.5f * (tb - ta) * da[q];
                    r2.w[q] = wb[q];
                }
            }
            if (nr[a] == 0) return kNone; // cannot happen for a valid box: answer nothing
        }
        // Separably, z then y then x: v[i][j][k] -> net over rows.
        float tz[kExactBoxSide][kExactBoxSide][3 * (kExactBoxSide - 2)], tyz[kExactBoxSide][3 * (kExactBoxSide - 2)][3 * (kExactBoxSide - 2)];
        for (int i = 0; i < n[0]; ++i)
            for (int j = 0; j < n[1]; ++j)
                for (int r = 0; r < nr[2]; ++r) {
                    const Row& w = rows[2][r];
                    tz[i][j][r] = w.w[0] * v[i][j][w.base] + w.w[1] * v[i][j][w.base + 1] + w.w[2] * v[i][j][w.base + 2];
                }
        float m = std::numeric_limits<float>::infinity();
        for (int i = 0; i < n[0]; ++i)
            for (int q = 0; q < nr[1]; ++q)
                for (int r = 0; r < nr[2]; ++r) {
                    const Row& w = rows[1][q];
                    tyz[i][q][r] = w.w[0] * tz[i][w.base][r] + w.w[1] * tz[i][w.base + 1][r] + w.w[2] * tz[i][w.base + 2][r];
                }
        for (int p = 0; p < nr[0]; ++p)
            for (int q = 0; q < nr[1]; ++q)
                for (int r = 0; r < nr[2]; ++r) {
                    const Row& w = rows[0][p];
                    m = std::min(m, w.w[0] * tyz[w.base][q][r] + w.w[1] * tyz[w.base + 1][q][r] +
                                        w.w[2] * tyz[w.base + 2][q][r]);
                }
        return m >= level + pad ? m - pad : kNone;
    }
    const float m = least();
    return m >= level + pad ? m - pad : kNone;
}

BBox3f VdbSdf::wsBounds() const { return mImpl->bounds; }

std::string VdbSdf::describe() const
{
    char buf[256];
    std::snprintf(buf, sizeof buf, "vdb grid '%s', voxel %g, %llu active voxels, %s, %s",
                  mImpl->grid->getName().c_str(), mImpl->voxelSize,
                  (unsigned long long)mImpl->grid->activeVoxelCount(),
                  mImpl->settings.interpolation == SdfInterpolation::Trilinear ? "trilinear"
                                                                                : "triquadratic",
                  mImpl->nano ? "nanovdb" : "openvdb");
    std::string out = buf;
    out += mImpl->widenNote;
    const VdbFarFieldInfo f = farField();
    if (f.built) {
        std::snprintf(buf, sizeof buf, ", far field voxel %g (%dx), %llu voxels, built in %.1f ms", f.voxelSize,
                      f.factor, (unsigned long long)f.activeVoxels, f.buildMs);
        out += buf;
    } else if (f.attempted) {
        std::snprintf(buf, sizeof buf, ", no far field (%s) after a %.1f ms build", f.note.c_str(), f.buildMs);
        out += buf;
    } else {
        out += ", no far field (" + f.note + ")";
    }
    return out;
}

float VdbSdf::gradientBound() const { return 1.7320508f; }

float VdbSdf::valueCeiling() const
{
    // Trilinear and B-spline weights are a partition of unity, >= 0: the interpolant is a convex
    // combination of the values it reads, up to the round-off of the sum (wsBoxFloor's pad).
    const float c = mImpl->floor.ceiling();
    return c + 1e-5f * (std::fabs(c) + float(mImpl->voxelSize));
}

const openvdb::FloatGrid& VdbSdf::grid() const { return *mImpl->grid; }
const VdbSdfSettings& VdbSdf::settings() const { return mImpl->settings; }
double VdbSdf::voxelSize() const { return mImpl->voxelSize; }
float VdbSdf::background() const { return mImpl->grid->background(); }
float VdbSdf::bakedBackground() const { return mImpl->bakedBackground; }
std::size_t VdbSdf::queryMemoryBytes() const
{
    return (mImpl->nano ? mImpl->nanoHandle.size() : 0) + farField().memoryBytes + mImpl->floor.memoryBytes();
}

} // namespace sdfcloth
