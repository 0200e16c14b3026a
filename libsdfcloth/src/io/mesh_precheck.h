// Private: cheap structural checks of mesh files before assimp reads them.
#pragma once

#include <cstdint>
#include <string>

namespace sdfcloth {

/// Each throws FormatError("<path>: cannot read mesh: <why>") when the file cannot be a
/// well-formed file of its format (truncated header or data, counts that do not match, values
/// that are not numbers, a missing 'endsolid'); fileSize is the file's size in bytes.
void precheckPly(const std::string& path, std::uintmax_t fileSize);
void precheckOff(const std::string& path, std::uintmax_t fileSize);
void precheckStl(const std::string& path, std::uintmax_t fileSize);
void precheckObj(const std::string& path, std::uintmax_t fileSize);

} // namespace sdfcloth
