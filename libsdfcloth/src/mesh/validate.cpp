#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sdfcloth {
namespace {

/// One directed use of an undirected edge: key = (min index << 32) | max index, and whether the
/// triangle traverses it from min to max. Sorting by (key, forward) groups all uses of an edge.
struct EdgeUse {
    std::uint64_t key;
    bool forward;
    bool operator<(const EdgeUse& o) const
    {
        return key != o.key ? key < o.key : forward < o.forward;
    }
};

bool isFiniteTri(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    return isFinite(a) && isFinite(b) && isFinite(c);
}

/// Twice the triangle's area, in double so slivers of a large mesh are not rounded to zero.
double doubleArea(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const double ux = double(b.x) - a.x, uy = double(b.y) - a.y, uz = double(b.z) - a.z;
    const double vx = double(c.x) - a.x, vy = double(c.y) - a.y, vz = double(c.z) - a.z;
    const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    return std::sqrt(cx * cx + cy * cy + cz * cz);
}

std::string countOf(std::size_t n, const char* singular, const char* plural)
{
    return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

} // namespace

MeshReport validateMesh(const TriMesh& mesh)
{
    MeshReport r;
    r.vertices = mesh.positions.size();
    r.triangles = mesh.triangles.size();

    for (const Vec3f& p : mesh.positions) {
        if (!isFinite(p)) ++r.nonFiniteVertices;
    }

    // "Zero area" is relative to the mesh's size, so the test means the same for a mesh in
    // millimetres and one in metres.
    const Vec3f ext = mesh.bounds().extent();
    const double diagSq = double(ext.x) * ext.x + double(ext.y) * ext.y + double(ext.z) * ext.z;
    const double minArea = 1e-12 * diagSq;

    std::vector<EdgeUse> edges;
    edges.reserve(3 * mesh.triangles.size());
    const std::uint64_t nv = mesh.positions.size();
    for (const Tri& t : mesh.triangles) {
        if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
            ++r.outOfRangeTriangles;
            continue; // its edges would name vertices that do not exist
        }
        const bool repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
        const Vec3f& a = mesh.positions[t[0]];
        const Vec3f& b = mesh.positions[t[1]];
        const Vec3f& c = mesh.positions[t[2]];
        if (repeated || !isFiniteTri(a, b, c) || 0.5 * doubleArea(a, b, c) <= minArea) {
            ++r.degenerateTriangles;
        }
        // A collapsed triangle (a,a,b) has no proper edges: it would add a-b and b-a and so turn
        // a good edge non-manifold. Zero-area triangles with distinct corners do take part:
        // they are often what closes a CAD mesh.
        if (repeated) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = t[k], j = t[(k + 1) % 3];
            const std::uint64_t lo = std::min(i, j), hi = std::max(i, j);
            edges.push_back({(lo << 32) | hi, i < j});
        }
    }

    std::sort(edges.begin(), edges.end());
    for (std::size_t b = 0; b < edges.size();) {
        std::size_t e = b + 1;
        while (e < edges.size() && edges[e].key == edges[b].key) ++e;
        const std::size_t uses = e - b;
        if (uses == 1) {
            ++r.boundaryEdges;
        } else if (uses == 2) {
            // Sorted by direction within the group, so equal ends mean equal directions.
            if (edges[b].forward == edges[b + 1].forward) ++r.inconsistentEdges;
        } else {
            ++r.nonManifoldEdges;
        }
        b = e;
    }
    return r;
}

std::string MeshReport::summary() const
{
    std::string s = countOf(triangles, "triangle", "triangles") + ", " +
                    countOf(vertices, "vertex", "vertices");
    const auto line = [&s](const std::string& text) { s += "\n" + text; };
    if (triangles == 0) line("no triangles (error)");
    if (nonFiniteVertices)
        line(countOf(nonFiniteVertices, "vertex", "vertices") + " with non-finite coordinates (error)");
    if (outOfRangeTriangles)
        line(countOf(outOfRangeTriangles, "triangle", "triangles") +
             " with out-of-range vertex indices (error)");
    if (degenerateTriangles)
        line(countOf(degenerateTriangles, "degenerate triangle", "degenerate triangles") +
             " (repeated index or zero area)");
    if (boundaryEdges)
        line(countOf(boundaryEdges, "boundary edge", "boundary edges") + " (not watertight)");
    if (nonManifoldEdges)
        line(countOf(nonManifoldEdges, "non-manifold edge", "non-manifold edges") +
             " (shared by 3 or more triangles)");
    if (inconsistentEdges)
        line(countOf(inconsistentEdges, "inconsistently oriented edge",
                     "inconsistently oriented edges") +
             " (neighbouring triangles with opposite winding)");
    if (isWatertight()) line("watertight (closed, manifold, consistently oriented)");
    return s;
}

void throwIfInvalid(const MeshReport& report, const std::string& source)
{
    if (!report.hasErrors()) return;
    std::string msg;
    const auto add = [&msg](const std::string& part) { msg += (msg.empty() ? "" : "; ") + part; };
    if (report.nonFiniteVertices)
        add(countOf(report.nonFiniteVertices, "vertex", "vertices") +
            " with non-finite coordinates");
    if (report.outOfRangeTriangles)
        add(countOf(report.outOfRangeTriangles, "triangle", "triangles") +
            " with vertex indices out of range (mesh has " + std::to_string(report.vertices) +
            " vertices)");
    if (report.triangles == 0) add("no triangles");
    throw FormatError(source + ": " + msg);
}

} // namespace sdfcloth
