#include <sdfcloth/mesh/tri_mesh.h>

namespace sdfcloth {

BBox3f TriMesh::bounds() const
{
    BBox3f box;
    // Non-finite vertices are reported by validateMesh(); letting one NaN or inf in here would
    // make every later voxel-size or padding computation meaningless.
    for (const Vec3f& p : positions) {
        if (isFinite(p)) box.expand(p);
    }
    return box;
}

} // namespace sdfcloth
