// Private: a structural check of .vdb files before OpenVDB reads them.
#pragma once

#include <cstdint>
#include <string>

namespace sdfcloth {

/// Walks the file's own layout (header, file metadata, grid descriptors, and each grid's
/// metadata, transform, tree topology and leaf buffers down to every compressed chunk's size
/// field) with every length checked against the bytes left in the file, so that no length
/// OpenVDB 10's reader later trusts can make it allocate more than the file size bounds.
/// Throws FormatError("<path>: cannot read VDB file: <what is wrong> (offset N)"), IoError when
/// the file cannot be read. fileSize: the file's size in bytes. Needs initializeOpenVdb() first
/// (it asks OpenVDB's registries which grid, metadata and map types exist).
void precheckVdb(const std::string& path, std::uintmax_t fileSize);

} // namespace sdfcloth
