#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace sdfcloth {

namespace {

/// Twice a triangle's area, in double so a sliver of a large mesh is not rounded to zero.
double doubleArea(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
    const double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    return std::sqrt(cx * cx + cy * cy + cz * cz);
}

/// 4 sqrt(3) A / (sum of squared edge lengths): 1 for an equilateral triangle, about 1.7 times
/// the height-to-base ratio for a sliver, 0 for zero area.
double triangleQuality(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const double l2 = double(lengthSq(b - a)) + double(lengthSq(c - b)) + double(lengthSq(a - c));
    return l2 > 0.0 ? 2.0 * std::sqrt(3.0) * doubleArea(a, b, c) / l2 : 0.0;
}

std::string countOf(std::size_t n, const char* singular, const char* plural)
{
    return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

} // namespace

std::string ClothDegeneracies::summary() const
{
    if (!any()) return "";
    std::string s;
    const auto add = [&s](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
    if (degenerateTriangles) {
        std::string t = countOf(degenerateTriangles, "zero-area triangle", "zero-area triangles");
        if (collapsedTriangles) t += " (" + std::to_string(collapsedTriangles) + " with a repeated index)";
        add(t);
    }
    if (unusedVertices) add(countOf(unusedVertices, "unused vertex", "unused vertices"));
    if (flooredMasses) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " raised to the floor %g kg", double(massFloorKg));
        add(countOf(flooredMasses, "mass", "masses") + buf);
    }
    if (zeroLengthEdges) add(countOf(zeroLengthEdges, "zero-length edge", "zero-length edges"));
    if (droppedHinges) add(countOf(droppedHinges, "degenerate hinge", "degenerate hinges") + " dropped");
    if (nonManifoldEdges) add(countOf(nonManifoldEdges, "non-manifold edge", "non-manifold edges") + " (no hinge)");
    return "degenerate cloth: " + s;
}

ClothModel makeClothModel(TriMesh mesh, float density)
{
    if (!(density > 0.f) || !std::isfinite(density)) {
        throw ValueError("cloth density: must be > 0 kg/m^2, got " + std::to_string(density));
    }
    // Only what no solver can give a meaning to is refused (indices out of range, non-finite
    // coordinates, no triangles); degenerate triangles are legal cloth and handled below.
    throwIfInvalid(validateMesh(mesh), "cloth mesh");
    ClothModel m;
    ClothDegeneracies& dg = m.degeneracies;
    const std::size_t n = mesh.positions.size();
    const std::size_t nt = mesh.triangles.size();
    // "Zero area" relative to the mesh's size, as validateMesh judges it.
    const Vec3f ext = mesh.bounds().extent();
    const double diagSq = double(ext.x) * ext.x + double(ext.y) * ext.y + double(ext.z) * ext.z;
    const double minDoubleArea = 2e-12 * diagSq;

    // Lumped masses: a third of each triangle's mass to each of its corners, summed in double
    // in triangle order (deterministic).
    std::vector<double> mass(n, 0.0);
    std::vector<char> used(n, 0), degenerate(nt, 0);
    for (std::size_t k = 0; k < nt; ++k) {
        const Tri& t = mesh.triangles[k];
        for (std::uint32_t v : t) used[v] = 1;
        const bool repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        const double a2 =
            repeated ? 0.0 : doubleArea(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
        if (repeated || !(a2 > minDoubleArea)) {
            ++dg.degenerateTriangles;
            if (repeated) ++dg.collapsedTriangles;
            degenerate[k] = 1;
            continue; // no area, no mass
        }
        for (std::uint32_t v : t) mass[v] += double(density) * 0.5 * a2 / 3.0;
    }
    // The floor: a vertex of only zero-area triangles (or of none) would otherwise have mass 0,
    // which the solver would read as pinned (w = 0), and a vertex of slivers a mass so small
    // that one XPBD step flings it. A mesh with no area at all gets density * (bbox diagonal)^2
    // spread over its vertices (any positive mass does there; the diagonal keeps it in scale).
    double positive = 0.0;
    std::size_t positiveCount = 0;
    for (double v : mass)
        if (v > 0.0) positive += v, ++positiveCount;
    double mean = positiveCount ? positive / double(positiveCount) : double(density) * diagSq / double(n);
    if (!(mean > 0.0) || !std::isfinite(mean)) mean = double(density) * 1e-6; // all vertices coincide
    const double floorKg = double(kMassFloorFraction) * mean;
    dg.massFloorKg = float(floorKg);
    m.mass.resize(n);
    m.invMass.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!used[i]) ++dg.unusedVertices;
        if (!(mass[i] >= floorKg)) {
            mass[i] = floorKg;
            ++dg.flooredMasses;
        }
        m.mass[i] = float(mass[i]);
        m.invMass[i] = 1.f / m.mass[i];
    }

    // Edges, each with the triangles that use it (sorted by (a, b), then triangle index).
    // Degenerate triangles add their edges (they keep their corners joined) but take no part in
    // hinges: they have no normal, and counted as a third triangle they would make the hinge of
    // two good neighbours non-manifold. A collapsed one, (a, a, b), adds its distinct edge once
    // (it would otherwise add a-b twice and pass for a hinge of itself).
    struct HalfEdge {
        Edge e;
        std::uint32_t tri;
    };
    constexpr std::uint32_t kDegenerateUse = 0xffffffffu; // sorts after every real triangle
    std::vector<HalfEdge> half;
    half.reserve(nt * 3);
    for (std::uint32_t t = 0; t < nt; ++t) {
        const Tri& tri = mesh.triangles[t];
        const std::uint32_t use = degenerate[t] ? kDegenerateUse : t;
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
            // (a, a, b) in any rotation: its one distinct edge, if it has one.
            const std::uint32_t a = std::min({tri[0], tri[1], tri[2]}), b = std::max({tri[0], tri[1], tri[2]});
            if (a != b) half.push_back({{a, b}, use});
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
            half.push_back({{std::min(a, b), std::max(a, b)}, use});
        }
    }
    std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
        return x.e != y.e ? x.e < y.e : x.tri < y.tri;
    });
    const auto opposite = [&](std::uint32_t t, const Edge& e) {
        for (std::uint32_t v : mesh.triangles[t])
            if (v != e[0] && v != e[1]) return v;
        return e[0];
    };
    for (std::size_t i = 0; i < half.size();) {
        std::size_t j = i;
        while (j < half.size() && half[j].e == half[i].e) ++j;
        const Edge e = half[i].e;
        m.edges.push_back(e);
        if (mesh.positions[e[0]] == mesh.positions[e[1]]) ++dg.zeroLengthEdges;
        // Degenerate triangles' uses sort last: the proper ones come first.
        std::size_t proper = 0;
        while (i + proper < j && half[i + proper].tri != kDegenerateUse) ++proper;
        if (proper > 2) ++dg.nonManifoldEdges;
        // Two uses, but one from a triangle without a normal: a hinge that cannot be.
        if (proper < 2 && j - i >= 2) ++dg.droppedHinges;
        if (proper == 2) {
            // Hinge (a, b, c, d): a-b in the winding order of the first triangle.
            const Tri& t0 = mesh.triangles[half[i].tri];
            std::uint32_t a = e[0], b = e[1];
            for (int k = 0; k < 3; ++k)
                if (t0[k] == e[1] && t0[(k + 1) % 3] == e[0]) std::swap(a, b);
            const std::uint32_t c = opposite(half[i].tri, e), d = opposite(half[i + 1].tri, e);
            const std::array<Vec3f, 4> x{mesh.positions[a], mesh.positions[b], mesh.positions[c], mesh.positions[d]};
            // No rest normal, no rest angle: bending there is undefined, so there is none. A
            // sliver's normal is defined but swings by O(1) when its corners move by its height,
            // which the other constraints do every substep: its hinge would fling the cloth.
            const auto& p = mesh.positions;
            if (c == d || isDegenerateHinge(x) || triangleQuality(p[a], p[b], p[c]) < kMinHingeTriangleQuality ||
                triangleQuality(p[a], p[b], p[d]) < kMinHingeTriangleQuality)
                ++dg.droppedHinges;
            else m.hinges.push_back({a, b, c, d});
        }
        i = j;
    }
    m.rest = std::move(mesh);
    return m;
}

void addPointMass(ClothModel& model, const std::vector<std::uint32_t>& vertices, float kg)
{
    if (!(kg > 0.f) || !std::isfinite(kg))
        throw ValueError("point mass: must be > 0 kg and finite, got " + std::to_string(kg));
    for (std::uint32_t v : vertices)
        if (v >= model.vertexCount())
            throw ValueError("point mass: vertex " + std::to_string(v) + " out of range (" +
                             std::to_string(model.vertexCount()) + " vertices)");
    for (std::uint32_t v : vertices) {
        model.mass[v] += kg;
        if (model.invMass[v] != 0.f) model.invMass[v] = 1.f / model.mass[v];
    }
}

ClothState makeRestState(const ClothModel& model)
{
    ClothState s;
    s.x = model.rest.positions;
    s.v.assign(s.x.size(), Vec3f{});
    s.xPrev = s.x;
    return s;
}

TriMesh makeRectangleMesh(const RectangleSettings& r)
{
    if (r.columns < 2 || r.rows < 2) throw ValueError("rectangle: needs at least 2 x 2 vertices");
    if (!(r.width > 0.f) || !(r.height > 0.f) || !std::isfinite(r.width) || !std::isfinite(r.height)) {
        throw ValueError("rectangle: width and height must be > 0 m");
    }
    const Vec3f u = normalizedOrZero(r.uAxis), v = normalizedOrZero(r.vAxis);
    if (lengthSq(u) == 0.f || lengthSq(v) == 0.f || lengthSq(cross(u, v)) < 1e-6f) {
        throw ValueError("rectangle: u and v axes must be non-zero and not parallel");
    }
    TriMesh m;
    m.positions.reserve(std::size_t(r.rows) * r.columns);
    for (int row = 0; row < r.rows; ++row) {
        const float t = -1.f + 2.f * float(row) / float(r.rows - 1);
        for (int c = 0; c < r.columns; ++c) {
            const float s = -1.f + 2.f * float(c) / float(r.columns - 1);
            m.positions.push_back(r.center + u * (0.5f * r.width * s) + v * (0.5f * r.height * t));
        }
    }
    const auto id = [&](int row, int c) { return std::uint32_t(row * r.columns + c); };
    for (int row = 0; row + 1 < r.rows; ++row) {
        for (int c = 0; c + 1 < r.columns; ++c) {
            const std::uint32_t p00 = id(row, c), p01 = id(row, c + 1), p10 = id(row + 1, c), p11 = id(row + 1, c + 1);
            if ((row + c) % 2 == 0) {
                m.triangles.push_back({p00, p01, p11});
                m.triangles.push_back({p00, p11, p10});
            } else {
                m.triangles.push_back({p00, p01, p10});
                m.triangles.push_back({p01, p11, p10});
            }
        }
    }
    return m;
}

ClothModel makeRectangleModel(const RectangleSettings& settings, float density)
{
    ClothModel m = makeClothModel(makeRectangleMesh(settings), density);
    m.gridRows = settings.rows;
    m.gridColumns = settings.columns;
    return m;
}

} // namespace sdfcloth
