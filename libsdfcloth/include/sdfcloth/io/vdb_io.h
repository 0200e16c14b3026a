// Reading and writing .vdb files (OpenVDB's own format, readable by Houdini, Blender and the
// openvdb command-line tools).
#pragma once

#include <openvdb/openvdb.h>

#include <string>

namespace sdfcloth {

/// openvdb::initialize(), once per process, thread-safe. Every function here calls it; call it
/// yourself before building OpenVDB grids by hand.
void initializeOpenVdb();

/// Writes `grids` (and file-level metadata) to `path` atomically: temp file in the same folder,
/// then rename, so a failure or a kill leaves either the old file or none. Throws IoError.
void writeVdb(const std::string& path, const openvdb::GridCPtrVec& grids,
              const openvdb::MetaMap& fileMetadata = openvdb::MetaMap());

/// Every grid in the file, fully loaded (no delayed loading: a truncated file fails here, not
/// later inside a query). Throws IoError (cannot open) or FormatError (not a VDB file,
/// truncated, corrupt), the message starting with the path.
openvdb::GridPtrVec readVdb(const std::string& path);

/// The float grid called `gridName`, or when it is empty the first float grid of the file by
/// name (OpenVDB's io::File lists grids by name, not in file order), preferring level sets.
/// Throws FormatError when there is none.
openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path, const std::string& gridName = "");

} // namespace sdfcloth
