// Mesh import through assimp, kept to the part of assimp that is safe on untrusted files.
//
// Debian's assimp 5.2.5 aborts the process (an ai_assert in TriangulateProcess) on some
// malformed PLY files, so no post-processing step runs here: the scene is read with no flags
// and everything a post-process would do (node transforms, triangulation, index checks,
// welding) is done below, where a bad file can only become a FormatError.
//
// More defences, all found by truncating and corrupting test files:
//  - when the importers for a file's extension reject it, assimp tries every other importer
//    on the bytes (a .glb holding a cut PLY header then hangs in the PLY reader). Each load
//    therefore unregisters all importers but those of the file's extension;
//  - PLY, OFF and ASCII STL files are checked before assimp sees them (see "format
//    pre-checks"): assimp hangs on truncated PLY headers and reads truncated or inconsistent
//    PLY/OFF/STL data without an error.
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <assimp/BaseImporter.h>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>
#include <unordered_map>

namespace sdfcloth {
namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path)
{
    std::string ext = fs::path(path).extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string joined(const std::vector<std::string>& items)
{
    std::string s;
    for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
    return s;
}

/// Leaves only the importers that claim `ext`, so assimp cannot hand a file that does not look
/// like its extension to some other, less robust reader.
void restrictImporters(Assimp::Importer& importer, const std::string& ext)
{
    std::vector<Assimp::BaseImporter*> others;
    for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
        Assimp::BaseImporter* imp = importer.GetImporter(i);
        if (!imp) continue;
        std::set<std::string> exts;
        imp->GetExtensionList(exts);
        if (!exts.count(ext)) others.push_back(imp);
    }
    // UnregisterLoader() only forgets an importer; the Importer then no longer deletes it.
    for (Assimp::BaseImporter* imp : others) {
        if (importer.UnregisterLoader(imp) == aiReturn_SUCCESS) delete imp;
    }
}

// ---- format pre-checks ------------------------------------------------------------------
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
std::vector<std::string_view> splitLines(std::string_view text)
{
    std::vector<std::string_view> lines;
    std::size_t pos = 0;
    while (pos < text.size()) {
        while (pos < text.size() && isLineEnd(text[pos])) ++pos;
        const std::size_t start = pos;
        while (pos < text.size() && !isLineEnd(text[pos])) ++pos;
        if (pos > start) lines.push_back(text.substr(start, pos - start));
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

/// PLY: assimp loops forever on a header without "end_header" (any truncated header), reads
/// an ASCII body with missing values without complaint, and allocates whatever counts a corrupt
/// header declares. Checks the header strictly, the ASCII body value by value, and that a
/// binary body is at least as long as its fixed-size fields.
void checkPly(const std::string& path, std::uintmax_t fileSize)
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
                                    tok[1] != "binary_big_endian"))
                bad("bad format line " + quoted(line));
            ascii = tok[1] == "ascii";
            sawFormat = true;
        } else if (tok[0] == "element") {
            Element e;
            if (tok.size() != 3 || !isUnsigned(tok[2], e.count)) bad("bad element line " + quoted(line));
            e.name = std::string(tok[1]);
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
    const std::vector<std::string_view> lines = splitLines(body);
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
                            quoted(lines[li]));
                    }
                }
            }
            if (t < e.isList.size()) bad("element '" + e.name + "' #" + std::to_string(i) + ": bad list count in " + quoted(lines[li]));
        }
    }
}

/// OFF: assimp 5.2.5 clamps out-of-range indices to the last vertex, reads face lines as
/// vertices when vertex lines are missing, silently drops faces past the end of a truncated
/// file and faces with more than 9 corners, and treats a blank or comment line as a face with
/// no corners. Checks the header, every vertex line and every face line.
void checkOff(const std::string& path, const std::string& bytes)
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
void checkStl(const std::string& path, std::uintmax_t fileSize)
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

/// Checks everything that can be checked without assimp, so that assimp only ever sees a
/// readable, non-empty, not-too-large file of a format we test.
void checkFile(const std::string& path, const MeshLoadSettings& settings,
               const Assimp::Importer& importer)
{
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw IoError(path + ": no such file");
    if (fs::is_directory(st)) throw IoError(path + ": is a directory, not a mesh file");

    const std::string ext = lowerExtension(path);
    const std::vector<std::string> supported = supportedMeshExtensions();
    if (std::find(supported.begin(), supported.end(), ext) == supported.end()) {
        throw FormatError(path + ": unsupported mesh file extension '" +
                          (ext.empty() ? std::string("(none)") : "." + ext) +
                          "' (supported: " + joined(supported) + ")");
    }
    if (!importer.IsExtensionSupported("." + ext)) {
        throw FormatError(path + ": this build of assimp cannot read '." + ext + "' files");
    }

    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
    }
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) throw IoError(path + ": cannot get file size: " + ec.message());
    if (size == 0) throw FormatError(path + ": empty file");
    if (size > settings.maxFileBytes) {
        throw FormatError(path + ": file is " + std::to_string(size) + " bytes, over the limit of " +
                          std::to_string(settings.maxFileBytes) + " bytes (maxFileBytes)");
    }
    if (ext == "ply") checkPly(path, size);
    if (ext == "off") checkOff(path, readBytes(path, 0, size));
    if (ext == "stl") checkStl(path, size);
}

/// Position key for welding: the bits of the three floats, with -0 folded into +0 (the same
/// point, and mirrored exports produce both).
struct PosKey {
    std::uint32_t b[3];
    bool operator==(const PosKey& o) const
    {
        return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2];
    }
};
struct PosKeyHash {
    std::size_t operator()(const PosKey& k) const
    {
        std::uint64_t h = 0x9E3779B97F4A7C15ull;
        for (std::uint32_t v : k.b) {
            h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
        }
        return std::size_t(h);
    }
};
PosKey keyOf(const Vec3f& p)
{
    PosKey k;
    for (int i = 0; i < 3; ++i) {
        const float f = p[i] == 0.f ? 0.f : p[i];
        std::memcpy(&k.b[i], &f, sizeof f);
    }
    return k;
}

/// Collects triangles from the scene into a TriMesh, keeping only referenced vertices in
/// first-use order, so the result depends only on the file (not on hash-map iteration order).
class SceneFlattener {
public:
    SceneFlattener(const std::string& path, const aiScene& scene, bool weld)
        : mPath(path), mScene(scene), mWeld(weld)
    {
    }

    TriMesh run()
    {
        if (mScene.mRootNode) {
            visit(*mScene.mRootNode, aiMatrix4x4());
        } else {
            // No node tree (some importers, some broken files): take every mesh untransformed.
            for (unsigned m = 0; m < mScene.mNumMeshes; ++m) addMesh(m, aiMatrix4x4());
        }
        return std::move(mOut);
    }

private:
    void visit(const aiNode& node, const aiMatrix4x4& parent)
    {
        // A malformed file could make the node graph deep or cyclic; a real scene is shallow.
        if (++mDepth > 1024) fail("node hierarchy deeper than 1024 levels");
        // Assimp matrices act on column vectors: world = parent * local.
        const aiMatrix4x4 world = parent * node.mTransformation;
        for (unsigned i = 0; i < node.mNumMeshes; ++i) {
            if (!node.mMeshes) fail("node '" + std::string(node.mName.C_Str()) + "' has no mesh list");
            addMesh(node.mMeshes[i], world);
        }
        for (unsigned c = 0; c < node.mNumChildren; ++c) {
            if (!node.mChildren || !node.mChildren[c]) fail("node with a missing child");
            visit(*node.mChildren[c], world);
        }
        --mDepth;
    }

    void addMesh(unsigned meshIndex, const aiMatrix4x4& m)
    {
        if (meshIndex >= mScene.mNumMeshes || !mScene.mMeshes || !mScene.mMeshes[meshIndex]) {
            fail("a node refers to mesh " + std::to_string(meshIndex) + " of " +
                 std::to_string(mScene.mNumMeshes));
        }
        const aiMesh& mesh = *mScene.mMeshes[meshIndex];
        const std::string name = "mesh " + std::to_string(meshIndex);
        if (mesh.mNumFaces > 0 && !mesh.mFaces) fail(name + " has no face array");

        const bool identity = m.IsIdentity();
        // A mirroring transform turns counter-clockwise into clockwise: swap two corners back.
        const bool mirrored = m.Determinant() < 0.f;
        // Per instance of the mesh: original vertex index -> output index (or ~0u if unused yet).
        std::vector<std::uint32_t> remap(mesh.mNumVertices, ~0u);
        const auto outIndex = [&](unsigned v) -> std::uint32_t {
            if (remap[v] != ~0u) return remap[v];
            const aiVector3D& src = mesh.mVertices[v];
            const aiVector3D p = identity ? src : m * src;
            const Vec3f pos{p.x, p.y, p.z};
            std::uint32_t idx;
            if (mWeld) {
                const auto [it, inserted] =
                    mWelded.emplace(keyOf(pos), std::uint32_t(mOut.positions.size()));
                if (inserted) mOut.positions.push_back(pos);
                idx = it->second;
            } else {
                idx = std::uint32_t(mOut.positions.size());
                mOut.positions.push_back(pos);
            }
            return remap[v] = idx;
        };

        for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
            const aiFace& face = mesh.mFaces[f];
            if (face.mNumIndices < 3) continue; // points and lines have no area to bound
            if (!face.mIndices) fail(name + " face " + std::to_string(f) + " has no index array");
            for (unsigned k = 0; k < face.mNumIndices; ++k) {
                if (face.mIndices[k] >= mesh.mNumVertices) {
                    fail(name + " face " + std::to_string(f) + " uses vertex index " +
                         std::to_string(face.mIndices[k]) + " but the mesh has " +
                         std::to_string(mesh.mNumVertices) + " vertices");
                }
            }
            if (!mesh.mVertices) fail(name + " has faces but no vertex positions");
            if (mOut.triangles.size() + face.mNumIndices > std::size_t(UINT32_MAX)) {
                fail("more triangles than 32-bit indices can address");
            }
            // Fan (0, k, k+1): exact for the convex polygons files contain in practice, and the
            // convention SOURCES.md counts were made with.
            const std::uint32_t a = outIndex(face.mIndices[0]);
            for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
                const std::uint32_t b = outIndex(face.mIndices[k]);
                const std::uint32_t c = outIndex(face.mIndices[k + 1]);
                mOut.triangles.push_back(mirrored ? Tri{a, c, b} : Tri{a, b, c});
            }
        }
    }

    [[noreturn]] void fail(const std::string& why) const
    {
        throw FormatError(mPath + ": cannot read mesh: " + why);
    }

    const std::string& mPath;
    const aiScene& mScene;
    const bool mWeld;
    int mDepth = 0;
    TriMesh mOut;
    std::unordered_map<PosKey, std::uint32_t, PosKeyHash> mWelded;
};

} // namespace

std::vector<std::string> supportedMeshExtensions()
{
    return {"obj", "stl", "ply", "off", "gltf", "glb"};
}

TriMesh loadMesh(const std::string& path, const MeshLoadSettings& settings)
{
    // Assimp logs nowhere unless someone created a DefaultLogger; the library never does, so
    // nothing reaches stdout (a tool may still install its own logger on purpose).
    Assimp::Importer importer;
    checkFile(path, settings, importer);
    restrictImporters(importer, lowerExtension(path));

    TriMesh mesh;
    try {
        // No post-processing at all (see the top of this file).
        const aiScene* scene = importer.ReadFile(path, 0u);
        if (!scene) {
            const char* why = importer.GetErrorString();
            throw FormatError(path + ": cannot read mesh: " +
                              (why && *why ? why : "assimp gave no reason"));
        }
        mesh = SceneFlattener(path, *scene, settings.joinIdenticalVertices).run();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw FormatError(path + ": cannot read mesh: out of memory (corrupt size fields?)");
    } catch (const std::exception& e) {
        // DeadlyImportError and friends, if assimp lets one escape ReadFile.
        throw FormatError(path + ": cannot read mesh: " + e.what());
    } catch (...) {
        throw FormatError(path + ": cannot read mesh: unknown assimp error");
    }

    if (mesh.triangles.empty()) throw FormatError(path + ": no triangles");
    throwIfInvalid(validateMesh(mesh), path);
    return mesh;
}

void saveMeshObj(const std::string& path, const TriMesh& mesh)
{
    writeFileAtomically(path, [&](const std::string& temp) {
        std::FILE* f = std::fopen(temp.c_str(), "wb");
        if (!f) throw IoError(path + ": cannot create '" + temp + "': " + std::strerror(errno));
        // %.9g: nine significant digits are enough for any float to read back bit-exact.
        std::fprintf(f, "# sdfcloth: %zu vertices, %zu triangles\n", mesh.positions.size(),
                     mesh.triangles.size());
        for (const Vec3f& p : mesh.positions) {
            std::fprintf(f, "v %.9g %.9g %.9g\n", double(p.x), double(p.y), double(p.z));
        }
        for (const Tri& t : mesh.triangles) {
            std::fprintf(f, "f %lu %lu %lu\n", (unsigned long)t[0] + 1, (unsigned long)t[1] + 1,
                         (unsigned long)t[2] + 1);
        }
        const bool ok = std::ferror(f) == 0;
        const int err = errno;
        if (std::fclose(f) != 0 || !ok) {
            throw IoError(path + ": write failed: " + std::strerror(ok ? errno : err));
        }
    });
}

} // namespace sdfcloth
