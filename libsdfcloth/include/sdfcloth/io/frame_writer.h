// Per-frame cloth output: one mesh file per written frame (OBJ with normals, or binary PLY),
// named so that DCC tools read the folder as a sequence (frame.0000.obj, frame.0001.obj, ...).
//
// Both writers are atomic (temp file + fsync + rename, util/atomic_file.h): a crash or Ctrl-C
// never leaves a half-written frame under its final name.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/util/vec.h>

#include <string>
#include <vector>

namespace sdfcloth {

/// The frame file formats.
enum class OutputFormat { Obj, Ply };
/// "obj", "ply".
const char* toString(OutputFormat f);

/// Area-weighted per-vertex normals: each vertex gets the normalised sum of the unnormalised
/// normals (p1-p0)x(p2-p0) of its triangles, accumulated in double in triangle order (so the
/// result is deterministic). Vertices with no (or only degenerate) triangles get (0, 0, 1), so
/// every normal has unit length. Throws ValueError for an index out of range.
std::vector<Vec3f> computeVertexNormals(const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles);

/// Wavefront OBJ: "v x y z" and "vn nx ny nz" per vertex (%.9g: floats read back bit-exact),
/// "f a//a b//b c//c" per triangle (1-based). Throws IoError (cannot write) or ValueError
/// (an index out of range, a non-finite position).
void writeFrameObj(const std::string& path, const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles);

/// Binary little-endian PLY: vertex x y z nx ny nz (float) and, given `velocities` (one per
/// vertex, [m/s]), vx vy vz after them (the names PLY readers map to a velocity: Houdini's
/// v, for motion blur); face "list uchar uint vertex_indices". Same errors as writeFrameObj,
/// and ValueError for velocities of another count or not finite.
void writeFramePly(const std::string& path, const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles,
                   const std::vector<Vec3f>* velocities = nullptr);

/// writeFrameObj or writeFramePly by format; OBJ has no place for `velocities` (ignored).
void writeFrame(const std::string& path, OutputFormat format, const std::vector<Vec3f>& positions,
                const std::vector<Tri>& triangles, const std::vector<Vec3f>* velocities = nullptr);

/// "<dir>/frame.0001.obj": the frame index zero-padded to at least 4 digits (more when needed:
/// frame.12345.ply), the extension from the format. Throws ValueError for a negative index.
std::string frameFileName(const std::string& dir, int frameIndex, OutputFormat format);

} // namespace sdfcloth
