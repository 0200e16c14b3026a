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
//  - PLY, OFF and ASCII STL files are checked before assimp sees them (mesh_precheck.cpp):
//    assimp hangs on truncated PLY headers and reads truncated or inconsistent
//    PLY/OFF/STL data without an error.
#include <sdfcloth/io/mesh_io.h>

#include "io/mesh_precheck.h"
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
    if (ext == "ply") precheckPly(path, size);
    if (ext == "off") precheckOff(path, size);
    if (ext == "stl") precheckStl(path, size);
    if (ext == "obj") precheckObj(path, size);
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
