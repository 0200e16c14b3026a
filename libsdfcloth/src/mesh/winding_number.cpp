// Generalized winding numbers: the exact O(T) sum of signed solid angles, and Barill et al.'s
// tree-accelerated approximation ("Fast Winding Numbers for Soups and Clouds", SIGGRAPH 2018).
//
// Conventions. With r = x - q (x on the surface, q the query), the winding number is
//   w(q) = 1/(4 pi) * integral_S  K(x) . n(x) dA,   K(x) = r / |r|^3,
// positive inside an outward-oriented closed surface. A node of the tree replaces its triangles
// by the Taylor expansion of K about the node's area-weighted centroid p~ (r := p~ - q below):
//   order 0:  K(p~) . N,                         N    = sum_t a_t n_t
//   order 1:  sum_ij dK_i/dx_j  C2_ji,            C2   = sum_t a_t (c_t - p~) (x) n_t
//   order 2:  1/2 sum_ijk d2K_i/dx_j dx_k C3_ijk,  C3_i = sum_t a_t n_t,i M_t
// where M_t = (1/a_t) integral_t (x - p~)(x - p~)^T dA is the triangle's exact second moment.
// Everything is computed in double; only the final answer is rounded to float.
#include <sdfcloth/mesh/winding_number.h>

#include "util/vec3d.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace sdfcloth {

namespace {

constexpr double kInv4Pi = 0.079577471545947667884441881686257181; // 1 / (4 pi)


/// Signed solid angle (steradians, in (-2 pi, 2 pi]) of the triangle with corners a, b, c given
/// relative to the query point (Van Oosterom & Strackee 1983). Positive when the query lies on
/// the back side of the triangle's normal (b - a) x (c - a), i.e. inside for outward meshes.
inline double solidAngle(const D3& a, const D3& b, const D3& c)
{
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double det = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    // A query on a corner or edge gives atan2(0, 0) or atan2(0, >0) = 0; one inside the
    // triangle gives +-2 pi. The winding number jumps by 1 across the surface, so any value
    // there is acceptable; what matters is that nothing is NaN.
    return 2.0 * std::atan2(det, den);
}

/// Corners of triangle t in double, or false when it has out-of-range indices or non-finite
/// corners (those are skipped everywhere, as validateMesh() would report them).
inline bool triangleCorners(const TriMesh& mesh, const Tri& t, D3 out[3])
{
    const std::size_t n = mesh.positions.size();
    for (int k = 0; k < 3; ++k) {
        if (t[k] >= n) return false;
        const Vec3f& v = mesh.positions[t[k]];
        if (!isFinite(v)) return false;
        out[k] = toD3(v);
    }
    return true;
}

} // namespace

double exactWindingNumber(const TriMesh& mesh, const Vec3f& p)
{
    const D3 q = toD3(p);
    double sum = 0.;
    D3 x[3];
    for (const Tri& t : mesh.triangles) {
        if (!triangleCorners(mesh, t, x)) continue;
        sum += solidAngle(x[0] - q, x[1] - q, x[2] - q);
    }
    return sum * kInv4Pi;
}

// ---- FastWindingNumber --------------------------------------------------------------------

struct FastWindingNumber::Impl {
    struct Node {
        D3 center;          ///< p~: area-weighted centroid of the node's triangles
        double farDistSq;   ///< (beta * radius)^2: beyond this the expansion is used
        D3 N;               ///< order 0: sum a_t n_t
        double C2[9];       ///< order 1: C2[3*j + i] = sum a_t (c_t - p~)_j n_t,i
        double C3[27];      ///< order 2: C3[9*i + 3*j + k] = sum a_t n_t,i (M_t)_jk
        std::uint32_t begin = 0, count = 0; ///< triangle range in tree order
        std::uint32_t right = 0;            ///< right child; the left child is this + 1
        bool leaf = false;
    };

    std::vector<Node> nodes;
    std::vector<D3> corners; ///< 3 per triangle, in tree order
    int order = 2;
    double beta = 2.;

    /// farScaleSq scales every node's far-field distance: 1 evaluates at the settings' beta,
    /// (b / beta)^2 at beta b.
    double eval(const D3& q, double farScaleSq = 1.) const;
};

namespace {

/// Nodes in the subtree of a range of n triangles split at the median: a function of n alone,
/// which fixes every node's index before any subtree is built.
std::uint32_t subtreeNodeCount(std::uint32_t n, std::uint32_t leafSize)
{
    if (n <= leafSize) return 1;
    return 1 + subtreeNodeCount(n / 2, leafSize) + subtreeNodeCount(n - n / 2, leafSize);
}

} // namespace

FastWindingNumber::FastWindingNumber(const TriMesh& mesh, const WindingNumberSettings& settings)
    : mImpl(std::make_unique<Impl>())
{
    Impl& impl = *mImpl;
    impl.order = std::clamp(settings.order, 0, 2);
    const std::uint32_t leafSize = std::uint32_t(std::max(settings.leafSize, 1));
    const double beta = std::isfinite(settings.beta) ? std::max(double(settings.beta), 0.) : 2.;
    impl.beta = beta;

    // Valid triangles only, with their corners, centroids and area vectors a_t n_t.
    std::vector<std::array<D3, 3>> tri;
    tri.reserve(mesh.triangles.size());
    for (const Tri& t : mesh.triangles) {
        std::array<D3, 3> x;
        if (triangleCorners(mesh, t, x.data())) tri.push_back(x);
    }
    const std::uint32_t T = std::uint32_t(tri.size());
    if (T == 0) return;

    std::vector<D3> centroid(T), areaVec(T);
    std::vector<double> area(T);
    for (std::uint32_t t = 0; t < T; ++t) {
        centroid[t] = (tri[t][0] + tri[t][1] + tri[t][2]) * (1. / 3.);
        areaVec[t] = cross(tri[t][1] - tri[t][0], tri[t][2] - tri[t][0]) * 0.5;
        area[t] = norm(areaVec[t]);
    }

    // Topology: serial, median split on the longest axis of the centroids' box, ties broken by
    // triangle index so that the order is fully defined. O(T log T) and cheap next to the
    // moments, so there is nothing to gain from parallelising it.
    std::vector<std::uint32_t> perm(T); // tree order -> valid-triangle index
    std::iota(perm.begin(), perm.end(), 0u);
    impl.nodes.resize(subtreeNodeCount(T, leafSize));
    struct Task { std::uint32_t node, begin, end; };
    std::vector<Task> todo{{0u, 0u, T}};
    while (!todo.empty()) {
        const Task task = todo.back();
        todo.pop_back();
        Impl::Node& node = impl.nodes[task.node];
        node.begin = task.begin;
        node.count = task.end - task.begin;
        if (node.count <= leafSize) {
            node.leaf = true;
            continue;
        }
        D3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
            const D3& c = centroid[perm[i]];
            lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)};
            hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
        }
        const D3 ext = hi - lo;
        const int axis = (ext.x >= ext.y && ext.x >= ext.z) ? 0 : (ext.y >= ext.z ? 1 : 2);
        const std::uint32_t half = node.count / 2;
        std::nth_element(perm.begin() + task.begin, perm.begin() + task.begin + half,
                         perm.begin() + task.end, [&](std::uint32_t a, std::uint32_t b) {
                             const double ca = comp(centroid[a], axis), cb = comp(centroid[b], axis);
                             return ca < cb || (ca == cb && a < b);
                         });
        node.right = task.node + 1 + subtreeNodeCount(half, leafSize);
        todo.push_back({node.right, task.begin + half, task.end});
        todo.push_back({task.node + 1, task.begin, task.begin + half});
    }

    impl.corners.resize(std::size_t(T) * 3);
    for (std::uint32_t i = 0; i < T; ++i)
        for (int k = 0; k < 3; ++k) impl.corners[3 * std::size_t(i) + k] = tri[perm[i]][k];

    // Moments, each node straight from its own (final, fixed-order) triangle range: O(T log T)
    // in all, and every sum runs in the same order whatever the thread count.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, impl.nodes.size(), 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t ni = r.begin(); ni != r.end(); ++ni) {
            Impl::Node& node = impl.nodes[ni];
            const std::uint32_t b = node.begin, e = node.begin + node.count;
            double A = 0.;
            D3 P, C;
            for (std::uint32_t i = b; i < e; ++i) {
                const std::uint32_t t = perm[i];
                A += area[t];
                P = P + centroid[t] * area[t];
                C = C + centroid[t];
            }
            // All-degenerate nodes (zero area) still need a centre for the radius test.
            const D3 pc = A > 0. ? P * (1. / A) : C * (1. / double(node.count));
            node.center = pc;

            double r2 = 0.;
            D3 N;
            std::fill(std::begin(node.C2), std::end(node.C2), 0.);
            std::fill(std::begin(node.C3), std::end(node.C3), 0.);
            for (std::uint32_t i = b; i < e; ++i) {
                const std::uint32_t t = perm[i];
                const D3 d[3] = {tri[t][0] - pc, tri[t][1] - pc, tri[t][2] - pc};
                for (const D3& di : d) r2 = std::max(r2, dot(di, di));
                const D3& an = areaVec[t];
                N = N + an;
                const D3 dc = centroid[t] - pc;
                for (int j = 0; j < 3; ++j)
                    for (int ii = 0; ii < 3; ++ii) node.C2[3 * j + ii] += comp(dc, j) * comp(an, ii);
                // integral_t (x - p~)(x - p~)^T dA = a/12 (sum_v d_v d_v^T + s s^T), s = sum_v d_v.
                const D3 s = d[0] + d[1] + d[2];
                double M[9];
                for (int j = 0; j < 3; ++j)
                    for (int k = 0; k < 3; ++k) {
                        double m = comp(s, j) * comp(s, k);
                        for (const D3& dv : d) m += comp(dv, j) * comp(dv, k);
                        M[3 * j + k] = m * (1. / 12.);
                    }
                for (int ii = 0; ii < 3; ++ii) {
                    const double ni_ = comp(an, ii); // a_t n_t,i; M already lacks the 1/a_t
                    for (int jk = 0; jk < 9; ++jk) node.C3[9 * ii + jk] += ni_ * M[jk];
                }
            }
            node.N = N;
            node.farDistSq = beta * beta * r2;
        }
    });
}

double FastWindingNumber::Impl::eval(const D3& q, double farScaleSq) const
{
    if (nodes.empty()) return 0.;
    double sum = 0.;
    // A median-split tree over < 2^32 triangles is at most 33 levels deep; a depth-first stack
    // holds at most one pending sibling per level.
    std::uint32_t stack[96];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes[stack[--top]];
        const D3 r = node.center - q;
        const double d2 = dot(r, r);
        if (d2 > node.farDistSq * farScaleSq) {
            const double id2 = 1. / d2, id1 = std::sqrt(id2), id3 = id1 * id2, id5 = id3 * id2;
            double w = dot(r, node.N) * id3;
            if (order >= 1) {
                const double* C = node.C2;
                const double tr = C[0] + C[4] + C[8];
                const double rCr = r.x * (C[0] * r.x + C[1] * r.y + C[2] * r.z)
                                 + r.y * (C[3] * r.x + C[4] * r.y + C[5] * r.z)
                                 + r.z * (C[6] * r.x + C[7] * r.y + C[8] * r.z);
                w += tr * id3 - 3. * rCr * id5;
            }
            if (order >= 2) {
                // d2K_i/dx_j dx_k = 15 r_i r_j r_k / |r|^7 - 3 (d_ij r_k + d_ik r_j + d_jk r_i) / |r|^5
                const double rr[3] = {r.x, r.y, r.z};
                double cubic = 0., mixed = 0., traced = 0.;
                for (int i = 0; i < 3; ++i) {
                    const double* Ci = node.C3 + 9 * i;
                    double Cr[3];
                    for (int j = 0; j < 3; ++j)
                        Cr[j] = Ci[3 * j] * rr[0] + Ci[3 * j + 1] * rr[1] + Ci[3 * j + 2] * rr[2];
                    cubic += rr[i] * (rr[0] * Cr[0] + rr[1] * Cr[1] + rr[2] * Cr[2]);
                    mixed += Cr[i];
                    traced += rr[i] * (Ci[0] + Ci[4] + Ci[8]);
                }
                w += 7.5 * cubic * id5 * id2 - 1.5 * (2. * mixed + traced) * id5;
            }
            sum += w; // already the solid angle: K . n dA integrates to steradians
        } else if (node.leaf) {
            const D3* x = corners.data() + 3 * std::size_t(node.begin);
            for (std::uint32_t i = 0; i < node.count; ++i, x += 3)
                sum += solidAngle(x[0] - q, x[1] - q, x[2] - q);
        } else {
            // Visit order does not change which terms are summed, only their order; it is
            // fixed (left first) so that answers are reproducible to the bit.
            const std::uint32_t self = std::uint32_t(&node - nodes.data());
            stack[top++] = node.right;
            stack[top++] = self + 1;
        }
    }
    return sum * kInv4Pi;
}

FastWindingNumber::~FastWindingNumber() = default;
FastWindingNumber::FastWindingNumber(FastWindingNumber&&) noexcept = default;
FastWindingNumber& FastWindingNumber::operator=(FastWindingNumber&&) noexcept = default;

float FastWindingNumber::operator()(const Vec3f& p) const
{
    return mImpl ? float(mImpl->eval(toD3(p))) : 0.f;
}

bool FastWindingNumber::isInside(const Vec3f& p) const
{
    if (!mImpl) return false;
    // The cheap pass (beta 1.25) was measured within 0.07 of the beta-2 value on the bunny's
    // band voxels; a margin of 0.3 around 0.5 leaves 4x headroom before the answer can flip.
    constexpr double kCheapBeta = 1.25, kMargin = 0.3;
    const D3 q = toD3(p);
    if (mImpl->beta > kCheapBeta) {
        const double s = kCheapBeta / mImpl->beta;
        const double w = mImpl->eval(q, s * s);
        if (std::fabs(std::fabs(w) - 0.5) > kMargin) return std::fabs(w) > 0.5;
    }
    return std::fabs(mImpl->eval(q)) > 0.5;
}

void FastWindingNumber::evaluate(const Vec3f* points, float* out, std::size_t n) const
{
    if (!mImpl) {
        std::fill(out, out + n, 0.f);
        return;
    }
    // Each point is independent, so any partition gives the same bits.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i)
            out[i] = float(mImpl->eval(toD3(points[i])));
    });
}

} // namespace sdfcloth
