// Mesh import through assimp: OBJ, STL, PLY, OFF, glTF and GLB (supportedMeshExtensions(); any
// other extension is refused, whatever else assimp could read).
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sdfcloth {

struct MeshLoadSettings {
    /// Weld vertices whose positions are bitwise identical (seams split by normals or UVs in
    /// the file are joined, so edges match up for validation).
    bool joinIdenticalVertices = true;
    /// Files larger than this are refused before assimp sees them (bytes).
    std::uint64_t maxFileBytes = std::uint64_t(4) << 30;
};

/// Loads every triangle of every mesh in the file (polygons are fan-triangulated, points and
/// lines are dropped) into one TriMesh, with each mesh's node transform applied.
/// Throws IoError (missing/unreadable file) or FormatError (empty, truncated, garbage, an
/// unsupported extension, zero triangles), the message starting with the file path.
TriMesh loadMesh(const std::string& path, const MeshLoadSettings& settings = {});

/// Writes a Wavefront OBJ (v/f lines only) atomically: temp file + rename.
void saveMeshObj(const std::string& path, const TriMesh& mesh);

/// Lower-case extensions (without the dot) that loadMesh() is tested on.
std::vector<std::string> supportedMeshExtensions();

} // namespace sdfcloth
