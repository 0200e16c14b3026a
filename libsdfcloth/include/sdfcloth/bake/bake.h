// Baking a triangle mesh into a sparse narrow-band level set (openvdb::FloatGrid).
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/util/progress.h>

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace sdfcloth {

/// How inside/outside is decided.
enum class SignMethod {
    /// FloodFill for watertight meshes (MeshReport::isWatertight), WindingNumber otherwise.
    Auto,
    /// OpenVDB's meshToSignedDistanceField: sign from the narrow band's surface crossings,
    /// propagated by flood fill. Fast and exact for closed meshes; wrong (leaks) for open ones.
    FloodFill,
    /// Generalized winding number (Barill et al. 2018 fast approximation) at every active voxel
    /// on top of OpenVDB's unsigned distance: inside where |w| > 0.5. Correct for holes, open
    /// surfaces, self-intersections and flipped patches; costs one winding query per voxel.
    WindingNumber,
};

/// "auto", "flood", "winding".
const char* toString(SignMethod m);
/// Parses the names toString() gives; throws ValueError naming the bad value.
SignMethod signMethodFromString(const std::string& s);

struct BakeSettings {
    /// Voxel edge length in world units. When > 0 it wins over `resolution`.
    double voxelSize = 0.0;
    /// Voxels along the longest axis of the mesh's bounding box, used when voxelSize is 0.
    int resolution = 256;
    /// Half-width of the narrow band outside / inside the surface, in voxels (>= 1).
    float exteriorBandVoxels = 3.f;
    float interiorBandVoxels = 3.f;
    SignMethod sign = SignMethod::Auto;
    /// Barill's beta for the winding-number sign (see FastWindingNumber).
    float windingBeta = 2.f;
    /// Refuse bakes whose estimated active voxel count (surface area / voxel^2 x band) is larger.
    /// 4 bytes per voxel plus ~50% of temporaries: 400M is ~2.5 GB of peak memory.
    std::uint64_t maxActiveVoxels = 400'000'000;
    /// Stages: "validate", "distance", "sign", "finish". May interrupt (see ProgressCallback).
    ProgressCallback progress;
};

struct BakeStats {
    double totalSeconds = 0, distanceSeconds = 0, signSeconds = 0;
    std::uint64_t activeVoxels = 0;
    std::uint64_t leafNodes = 0;
    std::uint64_t memoryBytes = 0; ///< in-core size of the grid's tree
    std::uint64_t estimatedActiveVoxels = 0; ///< what the budget check predicted
};

struct BakeResult {
    /// Level set named "surface", class GRID_LEVEL_SET, world-unit distances, background
    /// exteriorBand * voxelSize, interior tiles at -interiorBand * voxelSize, and sdfcloth:*
    /// metadata (voxel size, bands, sign method, settings, source, hash, version).
    openvdb::FloatGrid::Ptr grid;
    MeshReport meshReport;
    SignMethod signUsed = SignMethod::FloodFill; ///< never Auto
    std::string signReason;                      ///< why: "auto: mesh is watertight", ...
    double voxelSize = 0.0;
    BakeStats stats;
};

/// Bakes `mesh`. `sourceName` (a file path, or empty) goes into the grid's metadata.
/// Throws FormatError when the mesh has errors (non-finite, bad indices, no triangles),
/// ValueError for bad settings or a bake over budget, InterruptedError when progress said stop.
BakeResult bakeMesh(const TriMesh& mesh, const BakeSettings& settings, const std::string& sourceName = "");

/// Loads `path` (loadMesh), bakes it, and records the file name and its content hash.
BakeResult bakeMeshFile(const std::string& path, const BakeSettings& settings);

/// Records `path` and its content hash (sdfcloth:source_file, sdfcloth:source_hash; from
/// fileContentHash(), taken before the file was loaded) in the grid's metadata.
void stampSourceFile(openvdb::GridBase& grid, const std::string& path, const std::string& contentHash);

/// The voxel size bakeMesh() would use (checks the settings; throws ValueError).
double resolveVoxelSize(const TriMesh& mesh, const BakeSettings& settings);

/// Samples an Sdf (an analytic solid, anything with exact values) into a narrow-band level set
/// over `region` (world box; the band is added around it): the value at every voxel centre
/// (index * voxel) within exteriorBandM outside or interiorBandM inside the surface, then
/// a signed flood fill (background exteriorBandM, interior tiles -interiorBandM). Named
/// "surface", class GRID_LEVEL_SET. Whole 8^3 blocks whose centre is farther than the band
/// plus half the block diagonal are skipped (exact for distance fields). Throws ValueError for
/// voxel <= 0, bands <= 0 or an empty or unbounded region.
openvdb::FloatGrid::Ptr sampleSdfLevelSet(const Sdf& sdf, const BBox3f& region, double voxel, double exteriorBandM,
                                          double interiorBandM);

} // namespace sdfcloth
