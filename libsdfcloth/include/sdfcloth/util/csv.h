// CSV output: one field quoted as RFC 4180 wants it.
#pragma once

#include <string>

namespace sdfcloth {

/// `s` as one CSV field: as it is, or in double quotes (inner quotes doubled) where it holds a
/// comma, a quote or a line break.
inline std::string csvField(std::string s)
{
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    for (std::size_t i = 0; (i = s.find('"', i)) != std::string::npos; i += 2) s.insert(i, "\"");
    return "\"" + s + "\"";
}

} // namespace sdfcloth
