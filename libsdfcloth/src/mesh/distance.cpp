// Exact point-triangle and point-mesh distance (the reference the bake is checked against).
//
// The triangle query is Ericson's Voronoi-region method (Real-Time Collision Detection, 5.1.5),
// evaluated in double; zero-area triangles, where its face-region division breaks down, fall
// back to the closest of the three edge segments. The mesh query walks an AABB tree depth-first,
// nearer child first, pruned by the squared distance to each box.
#include <sdfcloth/mesh/distance.h>

#include "util/vec3d.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace sdfcloth {

namespace {


/// Closest point to p on segment [a, b] (a point when a == b).
inline D3 closestOnSegment(const D3& p, const D3& a, const D3& b)
{
    const D3 ab = b - a;
    const double l2 = dot(ab, ab);
    if (!(l2 > 0.)) return a;
    const double t = std::clamp(dot(p - a, ab) / l2, 0., 1.);
    return a + ab * t;
}

/// Closest point to p on triangle (a, b, c).
D3 closestOnTriangle(const D3& p, const D3& a, const D3& b, const D3& c)
{
    const D3 ab = b - a, ac = c - a;

    // Zero area (or so close that sin^2 of the angle at a is below double's resolution): the
    // triangle is its three edges. Checked up front because the face region below divides by
    // |ab x ac|^2.
    const D3 n = cross(ab, ac);
    if (!(dot(n, n) > 1e-16 * dot(ab, ab) * dot(ac, ac))) {
        const D3 q[3] = {closestOnSegment(p, a, b), closestOnSegment(p, b, c),
                         closestOnSegment(p, c, a)};
        int best = 0;
        double bestD2 = dot(q[0] - p, q[0] - p);
        for (int i = 1; i < 3; ++i) {
            const double d2 = dot(q[i] - p, q[i] - p);
            if (d2 < bestD2) { bestD2 = d2; best = i; }
        }
        return q[best];
    }

    const D3 ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0. && d2 <= 0.) return a; // vertex region A

    const D3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0. && d4 <= d3) return b; // vertex region B

    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0. && d1 >= 0. && d3 <= 0.) return a + ab * (d1 / (d1 - d3)); // edge AB

    const D3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0. && d5 <= d6) return c; // vertex region C

    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0. && d2 >= 0. && d6 <= 0.) return a + ac * (d2 / (d2 - d6)); // edge AC

    const double va = d3 * d6 - d5 * d4;
    if (va <= 0. && (d4 - d3) >= 0. && (d5 - d6) >= 0.) // edge BC
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));

    // Face region: barycentrics (u, v, w) = (va, vb, vc) / (va + vb + vc).
    const double denom = 1. / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

} // namespace

float pointTriangleDistanceSq(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c,
                              Vec3f* closest)
{
    const D3 pd = toD3(p);
    const D3 q = closestOnTriangle(pd, toD3(a), toD3(b), toD3(c));
    if (closest) *closest = toVec3f(q);
    const D3 d = q - pd;
    return float(dot(d, d));
}

// ---- MeshDistance -------------------------------------------------------------------------

struct MeshDistance::Impl {
    struct Node {
        float lo[3], hi[3];        ///< bounds of the node's triangles
        std::uint32_t begin = 0;   ///< leaf: first triangle (tree order); inner: right child
        std::uint32_t count = 0;   ///< leaf: triangle count; inner: 0 (left child is this + 1)
    };
    struct Triangle {
        D3 a, b, c;
        std::uint32_t id; ///< index into the mesh's triangle list
    };
    static constexpr std::uint32_t kLeafSize = 4;

    std::vector<Node> nodes;
    std::vector<Triangle> tris;

    /// Squared distance from p to the node's box (0 inside).
    static double boxDistSq(const Node& n, const D3& p)
    {
        const double v[3] = {p.x, p.y, p.z};
        double d2 = 0.;
        for (int k = 0; k < 3; ++k) {
            const double d = std::max({double(n.lo[k]) - v[k], 0., v[k] - double(n.hi[k])});
            d2 += d * d;
        }
        return d2;
    }
};

MeshDistance::MeshDistance(const TriMesh& mesh) : mImpl(std::make_unique<Impl>())
{
    Impl& impl = *mImpl;
    const std::size_t V = mesh.positions.size();
    std::vector<Impl::Triangle> all;
    all.reserve(mesh.triangles.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Tri& tri = mesh.triangles[t];
        if (tri[0] >= V || tri[1] >= V || tri[2] >= V) continue;
        const Vec3f &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]],
                    &c = mesh.positions[tri[2]];
        if (!isFinite(a) || !isFinite(b) || !isFinite(c)) continue;
        all.push_back({toD3(a), toD3(b), toD3(c), std::uint32_t(t)});
    }
    const std::uint32_t T = std::uint32_t(all.size());
    if (T == 0) return;

    std::vector<D3> centroid(T);
    for (std::uint32_t t = 0; t < T; ++t)
        centroid[t] = (all[t].a + all[t].b + all[t].c) * (1. / 3.);
    std::vector<std::uint32_t> order(T);
    std::iota(order.begin(), order.end(), 0u);

    // Serial and deterministic: median split on the longest axis of the centroids' box, ties
    // broken by index. Nodes are laid out depth-first (left child right after its parent).
    impl.nodes.reserve(2 * (T / Impl::kLeafSize + 1));
    struct Task { std::uint32_t parent, begin, end; }; // parent: inner node awaiting its right child
    constexpr std::uint32_t kNone = ~0u;
    std::vector<Task> todo{{kNone, 0u, T}};
    while (!todo.empty()) {
        const Task task = todo.back();
        todo.pop_back();
        const std::uint32_t self = std::uint32_t(impl.nodes.size());
        if (task.parent != kNone) impl.nodes[task.parent].begin = self;
        impl.nodes.emplace_back();
        Impl::Node node;
        float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
            const Impl::Triangle& t = all[order[i]];
            for (const D3* v : {&t.a, &t.b, &t.c}) {
                const double xyz[3] = {v->x, v->y, v->z};
                for (int k = 0; k < 3; ++k) {
                    // Corners are floats, so the float box is exact.
                    lo[k] = std::min(lo[k], float(xyz[k]));
                    hi[k] = std::max(hi[k], float(xyz[k]));
                }
            }
            const D3& c = centroid[order[i]];
            const double cx[3] = {c.x, c.y, c.z};
            for (int k = 0; k < 3; ++k) {
                clo[k] = std::min(clo[k], cx[k]);
                chi[k] = std::max(chi[k], cx[k]);
            }
        }
        std::copy(lo, lo + 3, node.lo);
        std::copy(hi, hi + 3, node.hi);
        const std::uint32_t n = task.end - task.begin;
        if (n <= Impl::kLeafSize) {
            node.begin = task.begin;
            node.count = n;
            impl.nodes[self] = node;
            continue;
        }
        impl.nodes[self] = node; // count 0: inner; begin (right child) patched when it is made
        const double ext[3] = {chi[0] - clo[0], chi[1] - clo[1], chi[2] - clo[2]};
        const int axis = (ext[0] >= ext[1] && ext[0] >= ext[2]) ? 0 : (ext[1] >= ext[2] ? 1 : 2);
        const std::uint32_t mid = task.begin + n / 2;
        auto key = [&](std::uint32_t t) {
            const D3& c = centroid[t];
            return axis == 0 ? c.x : (axis == 1 ? c.y : c.z);
        };
        std::nth_element(order.begin() + task.begin, order.begin() + mid, order.begin() + task.end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             const double ka = key(a), kb = key(b);
                             return ka < kb || (ka == kb && a < b);
                         });
        todo.push_back({self, mid, task.end});       // right: popped after the whole left subtree
        todo.push_back({kNone, task.begin, mid});    // left: next, so it lands at self + 1
    }
    impl.tris.resize(T);
    for (std::uint32_t i = 0; i < T; ++i) impl.tris[i] = all[order[i]];
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

MeshDistance::Hit MeshDistance::closest(const Vec3f& p, float maxDistance) const
{
    Hit hit;
    if (!mImpl || mImpl->nodes.empty() || !isFinite(p) || !(maxDistance >= 0.f)) return hit;
    const Impl& impl = *mImpl;
    const D3 q = toD3(p);

    double best2 = double(maxDistance) * double(maxDistance); // inf stays inf
    bool found = false;
    D3 bestPoint;
    std::uint32_t bestId = 0;

    struct Entry { std::uint32_t node; double d2; };
    Entry stack[128]; // median split: depth <= 33, one pending sibling per level
    int top = 0;
    stack[top++] = {0u, Impl::boxDistSq(impl.nodes[0], q)};
    while (top > 0) {
        const Entry e = stack[--top];
        if (e.d2 > best2) continue; // a closer triangle was found since this was pushed
        const Impl::Node& node = impl.nodes[e.node];
        if (node.count > 0) {
            for (std::uint32_t i = node.begin; i < node.begin + node.count; ++i) {
                const Impl::Triangle& t = impl.tris[i];
                const D3 c = closestOnTriangle(q, t.a, t.b, t.c);
                const double d2 = dot(c - q, c - q);
                // <= for the first hit so that one exactly at maxDistance counts as "within".
                if (d2 < best2 || (!found && d2 <= best2)) {
                    best2 = d2;
                    bestPoint = c;
                    bestId = t.id;
                    found = true;
                }
            }
            continue;
        }
        const std::uint32_t l = e.node + 1, r = node.begin;
        const double dl = Impl::boxDistSq(impl.nodes[l], q), dr = Impl::boxDistSq(impl.nodes[r], q);
        // Push the farther child first so the nearer one is searched first and shrinks best2.
        const bool leftFirst = dl <= dr;
        const Entry nearE = leftFirst ? Entry{l, dl} : Entry{r, dr};
        const Entry farE = leftFirst ? Entry{r, dr} : Entry{l, dl};
        if (farE.d2 <= best2) stack[top++] = farE;
        if (nearE.d2 <= best2) stack[top++] = nearE;
    }
    if (!found) return hit;
    hit.distance = float(std::sqrt(best2));
    hit.point = toVec3f(bestPoint);
    hit.triangle = bestId;
    return hit;
}

} // namespace sdfcloth
