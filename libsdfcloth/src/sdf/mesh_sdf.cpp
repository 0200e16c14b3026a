#include <sdfcloth/mesh/distance.h>
#include <sdfcloth/sdf/mesh_sdf.h>
#include <sdfcloth/util/errors.h>

#include <cmath>
#include <cstdio>

namespace sdfcloth {

struct MeshSdf::Impl {
    TriMesh mesh;
    MeshDistance distance;
    FastWindingNumber winding;
    float surfaceEps; // below this distance p is on the surface: use the face normal
    std::size_t validTriangles;

    Impl(TriMesh m, const WindingNumberSettings& w, std::size_t valid, float eps)
        : mesh(std::move(m)), distance(mesh), winding(mesh, w), surfaceEps(eps), validTriangles(valid)
    {
    }
};

namespace {
bool validTriangle(const TriMesh& m, const Tri& t)
{
    const std::size_t n = m.positions.size();
    if (t[0] >= n || t[1] >= n || t[2] >= n) return false;
    const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    if (!isFinite(a) || !isFinite(b) || !isFinite(c)) return false;
    return lengthSq(cross(b - a, c - a)) > 0.f;
}
} // namespace

MeshSdf::MeshSdf(TriMesh mesh, const WindingNumberSettings& winding)
{
    std::size_t valid = 0;
    for (const Tri& t : mesh.triangles) valid += validTriangle(mesh, t) ? 1 : 0;
    if (valid == 0) throw ValueError("MeshSdf: the mesh has no valid (finite, in-range, non-degenerate) triangle");
    const BBox3f box = mesh.bounds();
    const float size = length(box.max - box.min);
    mImpl = std::make_unique<Impl>(std::move(mesh), winding, valid, 1e-7f * size);
}

MeshSdf::~MeshSdf() = default;

float MeshSdf::wsValueAndGradient(const Vec3f& p, Vec3f* grad) const
{
    const MeshDistance::Hit hit = mImpl->distance.closest(p);
    const float sign = mImpl->winding.isInside(p) ? -1.f : 1.f;
    if (grad) {
        const Vec3f d = p - hit.point;
        if (hit.distance > mImpl->surfaceEps) {
            *grad = d * (sign / hit.distance);
        } else {
            // On the surface the direction to the closest point is noise: the face normal
            // (outward for a counter-clockwise mesh) is the limit of the gradient from outside.
            const Tri& t = mImpl->mesh.triangles[hit.triangle];
            const Vec3f& a = mImpl->mesh.positions[t[0]];
            *grad = normalizedOrZero(cross(mImpl->mesh.positions[t[1]] - a, mImpl->mesh.positions[t[2]] - a));
        }
    }
    return sign * hit.distance;
}

BBox3f MeshSdf::wsBounds() const { return mImpl->mesh.bounds(); }

std::string MeshSdf::describe() const
{
    char buf[160];
    std::snprintf(buf, sizeof buf, "mesh (%zu triangles, %zu valid; exact distance, winding-number sign)",
                  mImpl->mesh.triangles.size(), mImpl->validTriangles);
    return buf;
}

const TriMesh& MeshSdf::mesh() const { return mImpl->mesh; }

} // namespace sdfcloth
