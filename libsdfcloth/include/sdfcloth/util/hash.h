// Content hashes for provenance metadata (which source file a grid was baked from).
#pragma once

#include <cstddef>
#include <string>

namespace sdfcloth {

/// XXH3-128 of a byte buffer, as "xxh3-128:" followed by 32 lower-case hex digits.
std::string contentHash(const void* data, std::size_t size);

/// Same, of a whole file, streamed. Throws IoError when it cannot be read.
std::string fileContentHash(const std::string& path);

} // namespace sdfcloth
