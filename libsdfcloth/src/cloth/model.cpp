#include <sdfcloth/cloth/model.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sdfcloth {

ClothModel makeClothModel(TriMesh mesh, float density)
{
    if (!(density > 0.f) || !std::isfinite(density)) {
        throw ValueError("cloth density: must be > 0 kg/m^2, got " + std::to_string(density));
    }
    throwIfInvalid(validateMesh(mesh), "cloth mesh");
    ClothModel m;
    const std::size_t n = mesh.positions.size();
    m.mass.assign(n, 0.f);
    // Lumped masses: a third of each triangle's mass to each of its corners. Summed in
    // triangle order (deterministic).
    for (const Tri& t : mesh.triangles) {
        const Vec3f& a = mesh.positions[t[0]];
        const float area = 0.5f * length(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a));
        for (std::uint32_t v : t) m.mass[v] += density * area / 3.f;
    }
    m.invMass.resize(n);
    for (std::size_t i = 0; i < n; ++i) m.invMass[i] = m.mass[i] > 0.f ? 1.f / m.mass[i] : 0.f;

    // Edges, each with the triangles that use it (sorted by (a, b), then triangle index).
    struct HalfEdge {
        Edge e;
        std::uint32_t tri;
    };
    std::vector<HalfEdge> half;
    half.reserve(mesh.triangles.size() * 3);
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
        const Tri& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
            if (a == b) continue;
            half.push_back({{std::min(a, b), std::max(a, b)}, t});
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
        if (j - i == 2) {
            // Hinge (a, b, c, d): a-b in the winding order of the first triangle.
            const Tri& t0 = mesh.triangles[half[i].tri];
            std::uint32_t a = e[0], b = e[1];
            for (int k = 0; k < 3; ++k)
                if (t0[k] == e[1] && t0[(k + 1) % 3] == e[0]) std::swap(a, b);
            m.hinges.push_back({a, b, opposite(half[i].tri, e), opposite(half[i + 1].tri, e)});
        }
        i = j;
    }
    m.rest = std::move(mesh);
    return m;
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
