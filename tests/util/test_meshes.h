// Meshes built in code for tests, and a plain OBJ reader that shares no code with io/mesh_io
// (so reference computations on the team meshes do not depend on assimp or our welding).
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <string>

namespace sdfcloth::test {

/// Unit right tetrahedron at the origin, faces counter-clockwise seen from outside.
TriMesh makeTetrahedron();

/// UV sphere of the given radius: nu segments around z, nv bands pole to pole, outward.
/// With hemisphere set, only the bands of z >= 0 (nv even), open along the equator z = 0,
/// which is exactly planar.
TriMesh makeUVSphere(int nu, int nv, float radius = 1.f, Vec3f center = {}, bool hemisphere = false);

/// v and f lines only; polygons fan-triangulated; 1-based or negative indices; "a/b/c" tokens
/// keep the position index. No welding. Returns an empty mesh when the file cannot be read.
TriMesh readObjPlain(const std::string& path);

} // namespace sdfcloth::test
