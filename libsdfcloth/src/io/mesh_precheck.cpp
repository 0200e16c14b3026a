// Format pre-checks run before assimp sees a file: necessary conditions for a well-formed
// PLY, OFF or ASCII STL file (not full parsers), rejecting what truncating and corrupting test
// files showed assimp 5.2.5 to hang on or misread without an error.
#include "io/mesh_precheck.h"

#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string_view>
#include <vector>

namespace sdfcloth {
namespace {

// assimp 5.2.5 reads some broken files without complaint (or not at all, see the top of this
// file). These checks reject, before assimp runs, what fuzzing the test files showed it to
// misread: they are necessary conditions for a well-formed file, not full parsers.

[[noreturn]] void malformed(const std::string& path, const std::string& why)
{
    throw FormatError(path + ": cannot read mesh: " + why);
}

/// `size` bytes of the file from `offset` (clamped to its end).
std::string readBytes(const std::string& path, std::uintmax_t offset, std::uintmax_t size)
{
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(offset));
    std::string bytes(std::size_t(size), '\0');
    in.read(bytes.data(), std::streamsize(bytes.size()));
    if (in.bad()) throw IoError(path + ": read failed: " + std::strerror(errno));
    bytes.resize(std::size_t(in.gcount()));
    return bytes;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\v'; }
bool isLineEnd(char c) { return c == '\n' || c == '\r' || c == '\f'; }

/// Splits text into lines the way assimp's GetNextLine() does: any run of line-end characters
/// ends a line, so empty lines do not exist. `text` must outlive the views.
/// The non-empty lines of text; with `numbers`, each one's line number in the file too (text
/// starting on line firstLine; a line ends at '\n').
std::vector<std::string_view> splitLines(std::string_view text, std::vector<std::size_t>* numbers = nullptr,
                                         std::size_t firstLine = 1)
{
    std::vector<std::string_view> lines;
    std::size_t pos = 0, line = firstLine;
    while (pos < text.size()) {
        while (pos < text.size() && isLineEnd(text[pos])) line += text[pos++] == '\n';
        const std::size_t start = pos;
        while (pos < text.size() && !isLineEnd(text[pos])) ++pos;
        if (pos > start) {
            lines.push_back(text.substr(start, pos - start));
            if (numbers) numbers->push_back(line);
        }
    }
    return lines;
}

std::vector<std::string_view> splitTokens(std::string_view line)
{
    std::vector<std::string_view> tokens;
    std::size_t pos = 0;
    while (pos < line.size()) {
        while (pos < line.size() && isSpace(line[pos])) ++pos;
        const std::size_t start = pos;
        while (pos < line.size() && !isSpace(line[pos])) ++pos;
        if (pos > start) tokens.push_back(line.substr(start, pos - start));
    }
    return tokens;
}

bool isUnsigned(std::string_view t, std::uint64_t& value)
{
    if (t.empty() || t.size() > 18) return false;
    value = 0;
    for (char c : t) {
        if (c < '0' || c > '9') return false;
        value = value * 10 + std::uint64_t(c - '0');
    }
    return true;
}

/// A decimal number as text formats write them (nan/inf included: validateMesh reports those).
bool isNumber(std::string_view t)
{
    if (t.empty() || t.size() > 64) return false;
    char buf[72];
    std::memcpy(buf, t.data(), t.size());
    buf[t.size()] = '\0';
    char* end = nullptr;
    std::strtod(buf, &end);
    return end == buf + t.size();
}

std::string quoted(std::string_view s)
{
    std::string q(s.substr(0, 40));
    for (char& c : q) {
        if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
    }
    return "'" + q + (s.size() > 40 ? "...'" : "'");
}

} // namespace


/// PLY: assimp loops forever on a header without "end_header" (any truncated header), reads
/// an ASCII body with missing values without complaint, and allocates whatever counts a corrupt
/// header declares. Checks the header strictly, the ASCII body value by value, and that a
/// binary body is at least as long as its fixed-size fields.
void precheckPly(const std::string& path, std::uintmax_t fileSize)
{
    // The header is read first: a binary body is not needed, an ASCII one is read whole.
    constexpr std::size_t kMaxHeader = 1 << 20;
    std::string bytes = readBytes(path, 0, std::min<std::uintmax_t>(fileSize, kMaxHeader));
    const auto bad = [&path](const std::string& why) { malformed(path, "PLY: " + why); };
    const auto sizeOf = [](std::string_view t) -> int {
        if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
        if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
        if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
        if (t == "double" || t == "float64") return 8;
        return 0;
    };
    struct Element {
        std::string name;
        std::uint64_t count = 0;
        std::vector<bool> isList;        // per property
        std::uint64_t minBinaryBytes = 0; // fixed-size properties, plus each list's count field
    };
    std::vector<Element> elements;
    bool ascii = false, sawFormat = false, sawEnd = false;
    std::size_t pos = 0, lineNo = 0;
    while (pos < bytes.size()) {
        const std::size_t eol = bytes.find('\n', pos);
        if (eol == std::string::npos) break;
        std::string_view line(bytes.data() + pos, eol - pos);
        pos = eol + 1;
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        // assimp 5.2.5 reads a header name up to a NUL and then allocates from the bytes after
        // it (an 80 GB request; found by fuzz_mesh_ply): a header is printable text.
        for (const char ch : line) {
            const unsigned char u = static_cast<unsigned char>(ch);
            if ((u < 0x20 && u != '\t') || u == 0x7f)
                bad("control character (byte " + std::to_string(int(u)) + ") in header line " + std::to_string(lineNo));
        }
        const std::vector<std::string_view> tok = splitTokens(line);
        if (lineNo == 1) {
            if (line != "ply") bad("does not start with a 'ply' line");
            continue;
        }
        if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
        if (tok[0] == "end_header") {
            sawEnd = true;
            break;
        }
        if (tok[0] == "format") {
            if (tok.size() != 3 || (tok[1] != "ascii" && tok[1] != "binary_little_endian" &&
                                    tok[1] != "binary_big_endian") || tok[2] != "1.0")
                bad("bad format line " + quoted(line) + " (PLY 1.0: format ascii|binary_little_endian|binary_big_endian 1.0)");
            ascii = tok[1] == "ascii";
            sawFormat = true;
        } else if (tok[0] == "element") {
            Element e;
            if (tok.size() != 3 || !isUnsigned(tok[2], e.count)) bad("bad element line " + quoted(line));
            e.name = std::string(tok[1]);
            const unsigned char first = static_cast<unsigned char>(e.name[0]);
            if (!(std::isalpha(first) || first == '_')) bad("element name " + quoted(tok[1]) + " does not start with a letter");
            // assimp 5.2.5 merges same-named elements into one and then reads past them (heap
            // corruption under ASan; found by fuzz_mesh_ply, fuzz/regressions/fuzz_mesh_ply/).
            for (const Element& other : elements) {
                if (other.name == e.name) bad("element '" + e.name + "' declared twice");
            }
            elements.push_back(e);
        } else if (tok[0] == "property") {
            if (elements.empty()) bad("property before any element");
            Element& e = elements.back();
            if (tok.size() == 5 && tok[1] == "list" && sizeOf(tok[2]) && sizeOf(tok[3])) {
                e.isList.push_back(true);
                e.minBinaryBytes += std::uint64_t(sizeOf(tok[2]));
            } else if (tok.size() == 3 && sizeOf(tok[1])) {
                e.isList.push_back(false);
                e.minBinaryBytes += std::uint64_t(sizeOf(tok[1]));
            } else {
                bad("bad property line " + quoted(line));
            }
        } else {
            bad("unknown header keyword " + quoted(tok[0]) + " on line " + std::to_string(lineNo));
        }
    }
    if (!sawEnd) bad("header has no end_header line (truncated file?)");
    if (!sawFormat) bad("header has no format line");
    for (const Element& e : elements) {
        // Nothing to read per instance: a corrupt count would only make assimp spin.
        if (e.count > 0 && e.isList.empty()) bad("element '" + e.name + "' has no properties");
    }

    const std::uintmax_t bodySize = fileSize - pos;
    if (!ascii) {
        long double need = 0;
        for (const Element& e : elements) need += (long double)e.count * (long double)e.minBinaryBytes;
        if (need > (long double)bodySize) {
            bad("header declares more data than the file's " + std::to_string(bodySize) +
                " bytes after it (truncated file?)");
        }
        return; // assimp itself detects binary bodies that end early
    }
    if (bytes.size() < fileSize) bytes += readBytes(path, bytes.size(), fileSize - bytes.size());
    const std::string_view body(bytes.data() + pos, bytes.size() - pos);
    // ASCII: one line per element instance, as assimp reads them.
    std::vector<std::size_t> lineNumbers;
    const std::vector<std::string_view> lines = splitLines(body, &lineNumbers, lineNo + 1);
    const auto at = [&](std::size_t li) { return " (line " + std::to_string(lineNumbers[li]) + ")"; };
    std::size_t li = 0;
    for (const Element& e : elements) {
        if (e.count > lines.size() - li) {
            bad("element '" + e.name + "' declares " + std::to_string(e.count) + " lines but the file has " +
                std::to_string(lines.size() - li) + " left (truncated file?)");
        }
        for (std::uint64_t i = 0; i < e.count; ++i, ++li) {
            const std::vector<std::string_view> tok = splitTokens(lines[li]);
            std::size_t t = 0;
            for (bool list : e.isList) {
                std::uint64_t n = 1;
                if (list) {
                    if (t >= tok.size() || !isUnsigned(tok[t], n)) break;
                    ++t;
                }
                for (std::uint64_t k = 0; k < n; ++k, ++t) {
                    if (t >= tok.size() || !isNumber(tok[t])) {
                        bad("element '" + e.name + "' #" + std::to_string(i) + ": missing or bad value in " +
                            quoted(lines[li]) + at(li));
                    }
                }
            }
            if (t < e.isList.size())
                bad("element '" + e.name + "' #" + std::to_string(i) + ": bad list count in " + quoted(lines[li]) + at(li));
        }
    }
}

/// OFF: assimp 5.2.5 clamps out-of-range indices to the last vertex, reads face lines as
/// vertices when vertex lines are missing, silently drops faces past the end of a truncated
/// file and faces with more than 9 corners, and treats a blank or comment line as a face with
/// no corners. Checks the header, every vertex line and every face line.
static void checkOffBytes(const std::string& path, const std::string& bytes)
{
    const auto bad = [&path](const std::string& why) { malformed(path, "OFF: " + why); };
    if (bytes.find('\0') != std::string::npos) bad("NUL byte in a text file");
    const std::vector<std::string_view> lines = splitLines(bytes);
    std::size_t li = 0;
    // Header: the keyword, then vertex/face/edge counts, on one line or more; comment lines
    // may come between them.
    std::vector<std::string_view> head;
    while (li < lines.size() && head.size() < 4) {
        const std::vector<std::string_view> tok = splitTokens(lines[li++]);
        if (!tok.empty() && tok[0][0] == '#') continue; // a comment line
        head.insert(head.end(), tok.begin(), tok.end());
    }
    static const char* kKeywords[] = {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "STCOFF", "STNOFF", "STCNOFF"};
    if (head.empty() || std::none_of(std::begin(kKeywords), std::end(kKeywords),
                                     [&](const char* k) { return head[0] == k; })) {
        bad("does not start with an OFF keyword (4OFF, nOFF and header-less files are not supported)");
    }
    std::uint64_t nv = 0, nf = 0, ne = 0;
    if (head.size() != 4 || !isUnsigned(head[1], nv) || !isUnsigned(head[2], nf) || !isUnsigned(head[3], ne)) {
        bad("header needs exactly three counts: vertices faces edges");
    }
    if (nv == 0 || nf == 0) bad("header declares no vertices or no faces");
    const auto isComment = [](std::string_view line) {
        const std::vector<std::string_view> tok = splitTokens(line);
        return !tok.empty() && tok[0][0] == '#';
    };
    while (li < lines.size() && isComment(lines[li])) ++li; // between the header and the data
    if (nv + nf > lines.size() - li) {
        bad("header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
            " faces but the file has " + std::to_string(lines.size() - li) + " lines of data (truncated file?)");
    }
    for (std::uint64_t v = 0; v < nv; ++v, ++li) {
        if (lines[li].size() >= 4000) bad("vertex line " + std::to_string(v) + " is too long");
        const std::vector<std::string_view> tok = splitTokens(lines[li]);
        if (tok.size() < 3 || !isNumber(tok[0]) || !isNumber(tok[1]) || !isNumber(tok[2])) {
            bad("vertex " + std::to_string(v) + " is not three numbers: " + quoted(lines[li]));
        }
    }
    for (std::uint64_t f = 0; f < nf; ++f, ++li) {
        if (lines[li].size() >= 4000) bad("face line " + std::to_string(f) + " is too long");
        const std::vector<std::string_view> tok = splitTokens(lines[li]);
        std::uint64_t n = 0;
        if (tok.empty() || !isUnsigned(tok[0], n) || n == 0) {
            bad("face " + std::to_string(f) + " does not start with its corner count: " + quoted(lines[li]));
        }
        if (n > 9) bad("face " + std::to_string(f) + " has " + std::to_string(n) + " corners (assimp reads at most 9)");
        if (tok.size() < n + 1) bad("face " + std::to_string(f) + " lists fewer than " + std::to_string(n) + " corners");
        for (std::uint64_t k = 1; k <= n; ++k) {
            std::uint64_t idx = 0;
            if (!isUnsigned(tok[k], idx)) bad("face " + std::to_string(f) + ": bad vertex index " + quoted(tok[k]));
            if (idx >= nv) {
                bad("face " + std::to_string(f) + " uses vertex index " + std::to_string(idx) + " but the file has " +
                    std::to_string(nv) + " vertices");
            }
        }
    }
}

/// ASCII STL has no counts, so a truncated file looks like a smaller one to assimp; the closing
/// "endsolid" line is what shows it is complete. Binary STL is recognised as assimp does (the
/// size matches the facet count) and assimp checks that one itself.
void precheckStl(const std::string& path, std::uintmax_t fileSize)
{
    const std::string head = readBytes(path, 0, 84);
    if (head.size() == 84) {
        std::uint32_t facets = 0;
        std::memcpy(&facets, head.data() + 80, 4); // little-endian, as STL is, like x86/arm64
        if (84 + 50 * std::uint64_t(facets) == fileSize) return;
    }
    const std::size_t first = head.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || head.compare(first, 5, "solid") != 0) return; // assimp refuses it
    // The last line (an "endsolid" line is short; 4 KiB leaves room for a long solid name).
    const std::uintmax_t tailSize = std::min<std::uintmax_t>(fileSize, 4096);
    const std::string tail = readBytes(path, fileSize - tailSize, tailSize);
    const std::size_t lastEnd = tail.find_last_not_of(" \t\r\n\f\v");
    const std::size_t lastLine = tail.find_last_of("\r\n", lastEnd);
    const std::size_t start = tail.find_first_not_of(" \t", lastLine == std::string::npos ? 0 : lastLine + 1);
    if (start == std::string::npos || tail.compare(start, 8, "endsolid") != 0) {
        malformed(path, "ASCII STL does not end with an 'endsolid' line (truncated file?)");
    }
}


void precheckOff(const std::string& path, std::uintmax_t fileSize)
{
    checkOffBytes(path, readBytes(path, 0, fileSize));
}

/// OBJ: assimp reads "v 0.051750v 1 2" (a file cut mid-number and glued to the next line) as
/// a vertex without complaint. Checks the lines that carry geometry: v (3 to 7 numbers: x y z,
/// an optional w or an r g b colour), vn (3), vt (1 to 3), and f (3 or more corners, each
/// v, v/vt, v//vn or v/vt/vn with non-zero integer indices). Other lines (comments, groups,
/// materials, lines, points), lines continued with a trailing backslash and anything after a '#'
/// are left to assimp. Lines are numbered as in a text editor.
void precheckObj(const std::string& path, std::uintmax_t fileSize)
{
    const std::string bytes = readBytes(path, 0, fileSize);
    if (bytes.find('\0') != std::string::npos) malformed(path, "OBJ: NUL byte in a text file");
    const auto isIndex = [](std::string_view t) {
        if (!t.empty() && t[0] == '-') t.remove_prefix(1);
        std::uint64_t v = 0;
        return isUnsigned(t, v) && v > 0;
    };
    const auto isCorner = [&](std::string_view t) {
        const std::size_t a = t.find('/');
        if (a == std::string_view::npos) return isIndex(t);
        const std::size_t b = t.find('/', a + 1);
        const std::string_view vt = t.substr(a + 1, b == std::string_view::npos ? std::string_view::npos : b - a - 1);
        if (!isIndex(t.substr(0, a))) return false;
        if (b == std::string_view::npos) return isIndex(vt);                  // v/vt
        return (vt.empty() || isIndex(vt)) && isIndex(t.substr(b + 1));      // v//vn, v/vt/vn
    };
    std::size_t line = 1;
    std::size_t pos = 0;
    bool continued = false; // the line before ended in '\': this one is part of it, unchecked
    while (pos < bytes.size()) {
        std::size_t end = pos;
        while (end < bytes.size() && bytes[end] != '\n') ++end;
        std::string_view text(bytes.data() + pos, end - pos);
        while (!text.empty() && text.back() == '\r') text.remove_suffix(1);
        const bool skip = continued;
        continued = !text.empty() && text.back() == '\\';
        std::vector<std::string_view> tok = splitTokens(text);
        const auto comment = std::find_if(tok.begin(), tok.end(), [](std::string_view t) { return t[0] == '#'; });
        tok.erase(comment, tok.end());
        if (!tok.empty() && !skip && !continued) {
            const std::string_view key = tok[0];
            const auto bad = [&](const std::string& why) {
                malformed(path, "OBJ line " + std::to_string(line) + ": " + why + ": " + quoted(text));
            };
            std::size_t lo = 0, hi = 0;
            if (key == "v") lo = 3, hi = 7;
            else if (key == "vn") lo = 3, hi = 3;
            else if (key == "vt") lo = 1, hi = 3;
            if (hi > 0) {
                const std::size_t n = tok.size() - 1;
                for (std::size_t k = 1; k < tok.size(); ++k)
                    if (!isNumber(tok[k])) bad(quoted(tok[k]) + " is not a number");
                if (n < lo || n > hi)
                    bad(std::string(key) + " takes " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                        " numbers, this one has " + std::to_string(n));
            } else if (key == "f") {
                if (tok.size() < 4) bad("a face needs 3 or more corners");
                for (std::size_t k = 1; k < tok.size(); ++k)
                    if (!isCorner(tok[k])) bad(quoted(tok[k]) + " is not a corner (v, v/vt, v//vn or v/vt/vn)");
            }
        }
        pos = end + 1;
        ++line;
    }
}

} // namespace sdfcloth
