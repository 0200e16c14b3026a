// loadMesh() / saveMeshObj(): every supported format, node transforms, welding, and malformed
// files (which must become FormatError naming the path, never a crash).
#include "util/test_paths.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <gtest/gtest.h>

#include <cctype>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

// ---- the reference mesh -----------------------------------------------------------------

/// Corners of the box [1,2] x [2,2.5] x [3,4.5], vertex i = (bit0, bit1, bit2) of i.
/// Dyadic coordinates, so every text format (and assimp's inexact fast_atof) reads them exactly.
std::vector<Vec3f> boxCorners()
{
    std::vector<Vec3f> p;
    for (int i = 0; i < 8; ++i) {
        p.push_back({1.f + float(i & 1), 2.f + 0.5f * float((i >> 1) & 1), 3.f + 1.5f * float((i >> 2) & 1)});
    }
    return p;
}
/// Its six faces as quads, counter-clockwise seen from outside.
const std::vector<std::array<std::uint32_t, 4>> kBoxQuads = {
    {0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
constexpr float kBoxVolume = 1.f * 0.5f * 1.5f;

/// The box as loadMesh must return it: quads fanned into (a,b,c), (a,c,d).
TriMesh boxMesh()
{
    TriMesh m;
    m.positions = boxCorners();
    for (const auto& q : kBoxQuads) {
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    return m;
}

double signedVolume(const TriMesh& m)
{
    double v = 0;
    for (const Tri& t : m.triangles) {
        const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        v += double(dot(a, cross(b, c)));
    }
    return v / 6.0;
}

/// Same triangles in the same order with the same corner positions (vertex numbering may differ).
void expectSameTriangles(const TriMesh& got, const TriMesh& want, const Vec3f& offset = {})
{
    ASSERT_EQ(got.triangleCount(), want.triangleCount());
    for (std::size_t t = 0; t < want.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(got.positions.at(got.triangles[t][k]), want.positions[want.triangles[t][k]] + offset)
                << "triangle " << t << " corner " << k;
        }
    }
}

/// The checks every loaded copy of the box must pass.
void expectBox(const std::string& path)
{
    SCOPED_TRACE(path);
    TriMesh m;
    ASSERT_NO_THROW(m = loadMesh(path));
    const MeshReport r = validateMesh(m);
    EXPECT_EQ(r.triangles, 12u);
    EXPECT_EQ(r.vertices, 8u); // welded, whatever the format split
    EXPECT_TRUE(r.isWatertight()) << r.summary();
    EXPECT_EQ(r.degenerateTriangles, 0u);
    EXPECT_NEAR(signedVolume(m), kBoxVolume, 1e-6); // positive: still outward-oriented
    expectSameTriangles(m, boxMesh());
    const BBox3f b = m.bounds();
    EXPECT_EQ(b.min, Vec3f(1, 2, 3));
    EXPECT_EQ(b.max, Vec3f(2, 2.5f, 4.5f));
}

// ---- writing files ----------------------------------------------------------------------

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}
std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
std::string str(float f)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", double(f));
    return buf;
}
std::string xyz(const Vec3f& p) { return str(p.x) + " " + str(p.y) + " " + str(p.z); }

std::string boxObj()
{
    std::string s = "# box\no box\n";
    for (const Vec3f& p : boxCorners()) s += "v " + xyz(p) + "\n";
    for (const auto& q : kBoxQuads) {
        // Normals and texture coordinates per corner make assimp split every corner (seams).
        s += "f";
        for (std::uint32_t i : q) s += " " + std::to_string(i + 1) + "//" + std::to_string(1 + (i % 3));
        s += "\n";
    }
    s += "vn 1 0 0\nvn 0 1 0\nvn 0 0 1\n";
    return s;
}
std::string boxOff()
{
    std::string s = "OFF\n8 6 0\n";
    for (const Vec3f& p : boxCorners()) s += xyz(p) + "\n";
    for (const auto& q : kBoxQuads) {
        s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
             std::to_string(q[3]) + "\n";
    }
    return s;
}
std::string boxPlyAscii()
{
    std::string s = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3f& p : boxCorners()) s += xyz(p) + "\n";
    for (const auto& q : kBoxQuads) {
        s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
             std::to_string(q[3]) + "\n";
    }
    return s;
}
std::string boxStlAscii()
{
    const TriMesh m = boxMesh();
    std::string s = "solid box\n";
    for (const Tri& t : m.triangles) {
        const Vec3f n = normalizedOrZero(cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
        s += " facet normal " + xyz(n) + "\n  outer loop\n";
        for (std::uint32_t i : t) s += "   vertex " + xyz(m.positions[i]) + "\n";
        s += "  endloop\n endfacet\n";
    }
    return s + "endsolid box\n";
}

/// An aiScene holding `mesh` once per instance transform (under one root node), for
/// Assimp::Exporter. The scene owns (and its destructor frees) everything allocated here.
std::unique_ptr<aiScene> makeScene(const TriMesh& mesh, const std::vector<aiMatrix4x4>& instances)
{
    auto scene = std::make_unique<aiScene>();
    scene->mNumMaterials = 1;
    scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};
    auto* am = new aiMesh();
    am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    am->mMaterialIndex = 0;
    am->mNumVertices = unsigned(mesh.positions.size());
    am->mVertices = new aiVector3D[am->mNumVertices];
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
        am->mVertices[i] = {mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z};
    }
    am->mNumFaces = unsigned(mesh.triangles.size());
    am->mFaces = new aiFace[am->mNumFaces];
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
        am->mFaces[f].mNumIndices = 3;
        am->mFaces[f].mIndices = new unsigned[3]{mesh.triangles[f][0], mesh.triangles[f][1], mesh.triangles[f][2]};
    }
    scene->mNumMeshes = 1;
    scene->mMeshes = new aiMesh*[1]{am};
    scene->mRootNode = new aiNode("root");
    aiNode* root = scene->mRootNode;
    root->mNumChildren = unsigned(instances.size());
    root->mChildren = new aiNode*[instances.size()];
    for (std::size_t i = 0; i < instances.size(); ++i) {
        aiNode* n = new aiNode("instance" + std::to_string(i));
        n->mParent = root;
        n->mTransformation = instances[i];
        n->mNumMeshes = 1;
        n->mMeshes = new unsigned[1]{0};
        root->mChildren[i] = n;
    }
    return scene;
}

void exportScene(const aiScene& scene, const char* formatId, const std::string& path)
{
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(&scene, formatId, path), aiReturn_SUCCESS)
        << formatId << ": " << exporter.GetErrorString();
}

std::string junk(std::size_t n, unsigned seed)
{
    std::mt19937 rng(seed);
    std::string s(n, '\0');
    for (char& c : s) c = char(rng() & 0xff);
    return s;
}

/// loadMesh(path) must throw FormatError whose message contains the path (and `part`).
void expectFormatError(const std::string& path, const std::string& part = "")
{
    SCOPED_TRACE(path);
    try {
        const TriMesh m = loadMesh(path);
        ADD_FAILURE() << "expected FormatError, got " << validateMesh(m).summary();
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(path, 0), 0u) << what;
        EXPECT_NE(what.find(part), std::string::npos) << what;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected FormatError, got another exception: " << e.what();
    }
}

} // namespace

#if !SDFCLOTH_TEST_SHARED_MESHES

// ---- formats --------------------------------------------------------------------------

TEST(MeshIo, SupportedExtensions)
{
    EXPECT_EQ(supportedMeshExtensions(), (std::vector<std::string>{"obj", "stl", "ply", "off", "gltf", "glb"}));
}

TEST(MeshIo, ReadmesFormatListIsWhatTheLoaderAccepts)
{
    // README's first mention of the formats names every extension the loader takes, and
    // promises no others ("..." or "through assimp").
    const std::string readme = test::readFile(test::sourceDir() + "/README.md");
    const std::size_t at = readme.find("(OBJ, ");
    ASSERT_NE(at, std::string::npos);
    const std::string list = readme.substr(at, readme.find(')', at) - at);
    const auto upper = [](std::string t) {
        for (char& c : t) c = char(std::toupper(static_cast<unsigned char>(c)));
        return t;
    };
    for (const std::string& ext : supportedMeshExtensions())
        EXPECT_NE(upper(list).find(upper(ext)), std::string::npos) << ext << " missing from README's " << list;
    EXPECT_EQ(list.find("\u2026"), std::string::npos) << list;
    EXPECT_EQ(list.find("..."), std::string::npos) << list;
    EXPECT_EQ(list.find("assimp"), std::string::npos) << list;
}

TEST(MeshIo, LoadsHandWrittenTextFormats)
{
    const std::string dir = test::scratchDir("mesh_io_text");
    writeText(dir + "/box.obj", boxObj());
    writeText(dir + "/box.off", boxOff());
    writeText(dir + "/box.ply", boxPlyAscii());
    writeText(dir + "/box.stl", boxStlAscii());
    writeText(dir + "/BOX.OBJ", boxObj()); // extensions are case-insensitive
    for (const char* name : {"box.obj", "box.off", "box.ply", "box.stl", "BOX.OBJ"}) expectBox(dir + "/" + name);
}

TEST(MeshIo, LoadsBinaryFormatsWrittenByAssimp)
{
    const std::string dir = test::scratchDir("mesh_io_binary");
    const auto scene = makeScene(boxMesh(), {aiMatrix4x4()});
    exportScene(*scene, "stlb", dir + "/box.stl");
    exportScene(*scene, "plyb", dir + "/box.ply");
    exportScene(*scene, "gltf2", dir + "/box.gltf");
    exportScene(*scene, "glb2", dir + "/box.glb");
    // Make sure the binary writers really wrote binary (not a text fallback).
    EXPECT_EQ(readBytes(dir + "/box.stl").size(), 84u + 12u * 50u);
    EXPECT_NE(readBytes(dir + "/box.ply").find("format binary_little_endian"), std::string::npos);
    EXPECT_EQ(readBytes(dir + "/box.glb").substr(0, 4), "glTF");
    for (const char* name : {"box.stl", "box.ply", "box.gltf", "box.glb"}) expectBox(dir + "/" + name);
}

TEST(MeshIo, AppliesNodeTransformsPerInstanceAndKeepsMirroredWindingOutward)
{
    const std::string dir = test::scratchDir("mesh_io_nodes");
    aiMatrix4x4 shift;
    aiMatrix4x4::Translation(aiVector3D(10, 0, 0), shift);
    aiMatrix4x4 mirror; // x -> -x, then moved clear of the others
    aiMatrix4x4::Scaling(aiVector3D(-1, 1, 1), mirror);
    aiMatrix4x4 mirrorShift;
    aiMatrix4x4::Translation(aiVector3D(0, 0, 20), mirrorShift);
    const auto scene = makeScene(boxMesh(), {aiMatrix4x4(), shift, mirrorShift * mirror});
    for (const char* id : {"glb2", "gltf2"}) {
        const std::string path = dir + "/scene." + (std::string(id) == "glb2" ? "glb" : "gltf");
        exportScene(*scene, id, path);
        SCOPED_TRACE(path);
        const TriMesh m = loadMesh(path);
        const MeshReport r = validateMesh(m);
        EXPECT_EQ(r.triangles, 36u);
        EXPECT_EQ(r.vertices, 24u); // the instances do not touch, so nothing welds across them
        EXPECT_TRUE(r.isWatertight()) << r.summary();
        EXPECT_NEAR(signedVolume(m), 3 * kBoxVolume, 1e-5);
        const BBox3f b = m.bounds();
        EXPECT_EQ(b.min, Vec3f(-2, 2, 3));
        EXPECT_EQ(b.max, Vec3f(12, 2.5f, 24.5f));
        // Node order is file order: untransformed box first, then the shifted one.
        TriMesh first = m, second = m;
        first.triangles.resize(12);
        second.triangles.assign(m.triangles.begin() + 12, m.triangles.begin() + 24);
        expectSameTriangles(first, boxMesh());
        expectSameTriangles(second, boxMesh(), Vec3f(10, 0, 0));
    }
}

TEST(MeshIo, WeldingCanBeTurnedOff)
{
    const std::string dir = test::scratchDir("mesh_io_noweld");
    writeText(dir + "/box.stl", boxStlAscii());
    writeText(dir + "/box.ply", boxPlyAscii());
    MeshLoadSettings s;
    s.joinIdenticalVertices = false;
    // STL stores three corners per triangle: unwelded, every edge is a boundary.
    const MeshReport stl = validateMesh(loadMesh(dir + "/box.stl", s));
    EXPECT_EQ(stl.vertices, 36u);
    EXPECT_EQ(stl.boundaryEdges, 36u);
    // PLY shares vertices by index, which assimp keeps: the file's 8 vertices, still closed.
    const MeshReport ply = validateMesh(loadMesh(dir + "/box.ply", s));
    EXPECT_EQ(ply.vertices, 8u);
    EXPECT_TRUE(ply.isWatertight()) << ply.summary();
}

TEST(MeshIo, WeldsNegativeAndPositiveZero)
{
    const std::string dir = test::scratchDir("mesh_io_zero");
    writeText(dir + "/tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv -0 -0 -0\n"
                                "f 1 3 2\nf 5 2 4\nf 1 4 3\nf 2 3 4\n");
    const MeshReport r = validateMesh(loadMesh(dir + "/tet.obj"));
    EXPECT_EQ(r.vertices, 4u);
    EXPECT_TRUE(r.isWatertight()) << r.summary();
}

TEST(MeshIo, DropsPointsAndLinesAndFansPolygons)
{
    const std::string dir = test::scratchDir("mesh_io_prims");
    // A pentagon fan (3 triangles), a line and a point on vertices the triangles do not use.
    writeText(dir + "/mixed.obj", "v 0 0 0\nv 2 0 0\nv 3 2 0\nv 1 3 0\nv -1 2 0\nv 9 9 9\nv 8 8 8\n"
                                  "f 1 2 3 4 5\nl 6 7\np 7\n");
    const TriMesh m = loadMesh(dir + "/mixed.obj");
    ASSERT_EQ(m.triangleCount(), 3u);
    EXPECT_EQ(m.vertexCount(), 5u); // only vertices the triangles use are kept
    const Vec3f p[5] = {{0, 0, 0}, {2, 0, 0}, {3, 2, 0}, {1, 3, 0}, {-1, 2, 0}};
    for (int t = 0; t < 3; ++t) {
        EXPECT_EQ(m.positions[m.triangles[t][0]], p[0]);
        EXPECT_EQ(m.positions[m.triangles[t][1]], p[t + 1]);
        EXPECT_EQ(m.positions[m.triangles[t][2]], p[t + 2]);
    }
    EXPECT_EQ(validateMesh(m).boundaryEdges, 5u);
}

TEST(MeshIo, LoadingIsDeterministic)
{
    const std::string dir = test::scratchDir("mesh_io_determinism");
    writeText(dir + "/box.obj", boxObj());
    const TriMesh a = loadMesh(dir + "/box.obj");
    const TriMesh b = loadMesh(dir + "/box.obj");
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
}

TEST(MeshIo, AssimpPrintsNothing)
{
    const std::string dir = test::scratchDir("mesh_io_quiet");
    writeText(dir + "/box.obj", boxObj());
    writeText(dir + "/bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n");
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    EXPECT_NO_THROW(loadMesh(dir + "/box.obj"));
    EXPECT_THROW(loadMesh(dir + "/bad.ply"), FormatError);
    const std::string out = testing::internal::GetCapturedStdout();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(out, "");
    EXPECT_EQ(err, "");
}

// ---- saving ---------------------------------------------------------------------------

TEST(MeshIo, SaveObjRoundTripsFloatsExactly)
{
    const std::string dir = test::scratchDir("mesh_io_save");
    TriMesh m = boxMesh();
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1000.f, 1000.f);
    // Awkward values: not representable in few decimal digits, tiny, huge, negative zero.
    for (Vec3f& p : m.positions) p = {u(rng) * 1e-3f, u(rng), u(rng) * 1e3f};
    m.positions[0] = {-0.f, 1e-30f, 3.4e38f};
    const std::string path = dir + "/out.obj";
    saveMeshObj(path, m);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1); // no temp left

    // Parsed with a correctly rounding reader, every float comes back bit-exact.
    std::istringstream in(readBytes(path));
    std::string line;
    TriMesh back;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0) {
            char* end = nullptr;
            Vec3f p;
            p.x = std::strtof(line.c_str() + 2, &end);
            p.y = std::strtof(end, &end);
            p.z = std::strtof(end, &end);
            back.positions.push_back(p);
        } else if (line.rfind("f ", 0) == 0) {
            unsigned a, b, c;
            ASSERT_EQ(std::sscanf(line.c_str(), "f %u %u %u", &a, &b, &c), 3) << line;
            back.triangles.push_back({a - 1, b - 1, c - 1});
        }
    }
    ASSERT_EQ(back.positions.size(), m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(std::memcmp(&back.positions[i][k], &m.positions[i][k], sizeof(float)), 0)
                << "vertex " << i << " axis " << k;
        }
    }
    EXPECT_EQ(back.triangles, m.triangles);

    // Through assimp: same triangles and vertex count, positions within a few ulps, because
    // assimp's fast_atof is not correctly rounded (and scales exponents in float).
    const TriMesh loaded = loadMesh(path);
    ASSERT_EQ(loaded.triangleCount(), m.triangleCount());
    EXPECT_EQ(loaded.vertexCount(), m.vertexCount());
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const Vec3f got = loaded.positions[loaded.triangles[t][k]];
            const Vec3f want = m.positions[m.triangles[t][k]];
            for (int c = 0; c < 3; ++c) {
                EXPECT_NEAR(got[c], want[c], 4 * std::abs(want[c]) * 1.2e-7f) << "triangle " << t << " corner " << k;
            }
        }
    }
}

TEST(MeshIo, SaveObjIntoMissingFolderIsIoError)
{
    EXPECT_THROW(saveMeshObj("/nonexistent-dir-sdfcloth/x.obj", boxMesh()), IoError);
}

// ---- bad files ------------------------------------------------------------------------

TEST(MeshIo, MissingFileOrFolderIsIoErrorNamingThePath)
{
    const std::string dir = test::scratchDir("mesh_io_missing");
    for (const std::string path : {dir + "/nope.obj", dir}) {
        try {
            loadMesh(path);
            ADD_FAILURE() << "expected IoError for " << path;
        } catch (const IoError& e) {
            EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
        }
    }
}

TEST(MeshIo, UnreadableFileIsIoError)
{
    const std::string dir = test::scratchDir("mesh_io_unreadable");
    // A folder under a mesh's name cannot be read by anyone, root included.
    fs::create_directories(dir + "/folder.obj");
    EXPECT_THROW(loadMesh(dir + "/folder.obj"), IoError);
    // Permissions only bind non-root users (CI runs as root, developers may not).
    if (::geteuid() != 0) {
        writeText(dir + "/box.obj", boxObj());
        fs::permissions(dir + "/box.obj", fs::perms::none);
        EXPECT_THROW(loadMesh(dir + "/box.obj"), IoError);
        fs::permissions(dir + "/box.obj", fs::perms::owner_all);
    }
}

TEST(MeshIo, EmptyAndOversizedFilesAreRefusedBeforeAssimp)
{
    const std::string dir = test::scratchDir("mesh_io_size");
    for (const char* ext : {"obj", "stl", "ply", "off", "gltf", "glb"}) {
        writeText(dir + "/empty." + ext, "");
        expectFormatError(dir + "/empty." + ext, "empty file");
    }
    writeText(dir + "/box.obj", boxObj());
    MeshLoadSettings s;
    s.maxFileBytes = 100;
    try {
        loadMesh(dir + "/box.obj", s);
        ADD_FAILURE() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("maxFileBytes"), std::string::npos) << e.what();
    }
}

TEST(MeshIo, UnsupportedExtensionNamesItAndTheSupportedOnes)
{
    const std::string dir = test::scratchDir("mesh_io_ext");
    writeText(dir + "/box.xyz123", boxObj());
    writeText(dir + "/box", boxObj());
    writeText(dir + "/box.3ds", boxObj()); // assimp reads 3DS, but we do not test it
    expectFormatError(dir + "/box.xyz123", "'.xyz123' (supported: obj, stl, ply, off, gltf, glb)");
    expectFormatError(dir + "/box", "'(none)'");
    expectFormatError(dir + "/box.3ds", "'.3ds'");
}

TEST(MeshIo, BinaryJunkIsFormatError)
{
    const std::string dir = test::scratchDir("mesh_io_junk");
    unsigned seed = 1;
    for (const char* ext : {"obj", "ply", "stl", "off", "gltf", "glb"}) {
        for (std::size_t size : {1u, 7u, 83u, 84u, 4096u}) {
            const std::string path = dir + "/junk" + std::to_string(size) + "." + ext;
            writeText(path, junk(size, seed++));
            expectFormatError(path);
        }
    }
}

TEST(MeshIo, TruncatedBinaryStlAndPlyAreFormatErrors)
{
    const std::string dir = test::scratchDir("mesh_io_truncated");
    const auto scene = makeScene(boxMesh(), {aiMatrix4x4()});
    exportScene(*scene, "stlb", dir + "/full.stl");
    exportScene(*scene, "plyb", dir + "/full.ply");
    const std::string stl = readBytes(dir + "/full.stl");
    const std::string ply = readBytes(dir + "/full.ply");
    // STL: header intact, facet count says 12, facets cut mid-way.
    writeText(dir + "/cut.stl", stl.substr(0, 84 + 5 * 50 + 17));
    expectFormatError(dir + "/cut.stl", "cannot read mesh");
    // PLY: header intact, vertex data cut mid-way, and faces cut mid-way.
    const std::size_t body = ply.find("end_header\n") + 11;
    writeText(dir + "/cut_vertices.ply", ply.substr(0, body + 3 * 12 + 5));
    expectFormatError(dir + "/cut_vertices.ply", "cannot read mesh");
    writeText(dir + "/cut_faces.ply", ply.substr(0, ply.size() - 7));
    expectFormatError(dir + "/cut_faces.ply", "cannot read mesh");
    // ASCII PLY cut in the face list.
    const std::string text = boxPlyAscii();
    writeText(dir + "/cut_ascii.ply", text.substr(0, text.size() - 12));
    expectFormatError(dir + "/cut_ascii.ply", "cannot read mesh");
}

TEST(MeshIo, ObjWithoutFacesHasNoTriangles)
{
    const std::string dir = test::scratchDir("mesh_io_nofaces");
    writeText(dir + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    expectFormatError(dir + "/points.obj", ": no triangles");
    writeText(dir + "/lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n");
    expectFormatError(dir + "/lines.obj", ": no triangles");
}

TEST(MeshIo, NonFiniteCoordinatesAreFormatErrorsWithTheCount)
{
    const std::string dir = test::scratchDir("mesh_io_nan");
    writeText(dir + "/nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 inf\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    expectFormatError(dir + "/nan.obj", ": 2 vertices with non-finite coordinates");
}

TEST(MeshIo, OutOfRangeFaceIndexIsFormatError)
{
    const std::string dir = test::scratchDir("mesh_io_range");
    writeText(dir + "/range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    expectFormatError(dir + "/range.obj");
    writeText(dir + "/range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    expectFormatError(dir + "/range.off");
    writeText(dir + "/range.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                  "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    expectFormatError(dir + "/range.ply");
}

TEST(MeshIo, InputsAssimpMisreadsAreRefusedFirst)
{
    // Each of these makes assimp 5.2.5 hang, allocate gigabytes, or return a wrong mesh
    // without an error; loadMesh must refuse them quickly.
    const std::string dir = test::scratchDir("mesh_io_quirks");
    const auto scene = makeScene(boxMesh(), {aiMatrix4x4()});
    exportScene(*scene, "plyb", dir + "/full.ply");
    const std::string ply = readBytes(dir + "/full.ply");
    const std::string cutHeader = ply.substr(0, ply.find("end_header") + 5);

    // PLY header without end_header: assimp's header parser never returns.
    writeText(dir + "/cut_header.ply", cutHeader);
    expectFormatError(dir + "/cut_header.ply", "no end_header");
    // The same bytes behind other extensions: assimp would fall back to its PLY reader.
    writeText(dir + "/cut_header.glb", cutHeader);
    expectFormatError(dir + "/cut_header.glb", "cannot read mesh");
    writeText(dir + "/cut_header.gltf", cutHeader);
    expectFormatError(dir + "/cut_header.gltf", "cannot read mesh");
    // Counts far beyond the file's size.
    writeText(dir + "/huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\n"
                                 "property float y\nproperty float z\nend_header\n" + std::string(36, '\0'));
    expectFormatError(dir + "/huge.ply", "more data than the file");
    writeText(dir + "/noprops.ply", "ply\nformat ascii 1.0\nelement junk 4000000000\nend_header\n");
    expectFormatError(dir + "/noprops.ply", "no properties");
    writeText(dir + "/huge.off", "OFF\n2000000000 1 0\n0 0 0\n");
    expectFormatError(dir + "/huge.off", "truncated");
    // ASCII PLY with values missing from a face line (assimp fills in whatever it likes).
    writeText(dir + "/short_face.ply", boxPlyAscii().substr(0, boxPlyAscii().size() - 5) + "\n");
    expectFormatError(dir + "/short_face.ply", "missing or bad value");
    // The message names the file's line (header 4 lines, a blank line, then the bad vertex).
    writeText(dir + "/bad_value.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n"
                                      "0.5\n\nx\n");
    expectFormatError(dir + "/bad_value.ply", "element 'vertex' #1: missing or bad value in 'x' (line 8)");

    // OFF: truncated face list (assimp drops the missing faces), a face line where a vertex
    // line should be (read as a vertex), and polygons of more than 9 corners (dropped).
    const std::string off = boxOff();
    writeText(dir + "/cut.off", off.substr(0, off.rfind("\n4 ") + 1)); // last face line gone
    expectFormatError(dir + "/cut.off", "truncated");
    writeText(dir + "/few_vertices.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expectFormatError(dir + "/few_vertices.off", "truncated");
    writeText(dir + "/big_polygon.off", "OFF\n10 1 0\n" + std::string("0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 0\n"
                                        "3 3 0\n4 4 0\n5 5 0\n6 6 0\n7 7 0\n") + "10 0 1 2 3 4 5 6 7 8 9\n");
    expectFormatError(dir + "/big_polygon.off", "at most 9");
    writeText(dir + "/blank_face.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n   \n3 0 1 2\n");
    expectFormatError(dir + "/blank_face.off", "corner count");

    // OBJ cut mid-number and glued to the next line: assimp reads "v 0.051750v 1 2" as a vertex.
    const std::string tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    writeText(dir + "/glued.obj", tet + "v 0.051750v 1 2\n");
    expectFormatError(dir + "/glued.obj", "OBJ line 9: '0.051750v' is not a number: 'v 0.051750v 1 2'");
    writeText(dir + "/short_vertex.obj", "v 0 0\n" + tet);
    expectFormatError(dir + "/short_vertex.obj", "OBJ line 1: v takes 3 to 7 numbers, this one has 2");
    writeText(dir + "/bad_corner.obj", tet + "f 1 2 x\n");
    expectFormatError(dir + "/bad_corner.obj", "OBJ line 9: 'x' is not a corner");
    writeText(dir + "/zero_index.obj", tet + "f 0 1 2\n");
    expectFormatError(dir + "/zero_index.obj", "'0' is not a corner");
    // What exporters write is fine: corners with texture and normal indices, negative
    // (relative) indices, comments, colours after the position, CRLF.
    writeText(dir + "/exporters.obj", "# a comment\r\nmtllib a.mtl\r\no thing\r\nv 0 0 0 1 0 0\r\nv 1 0 0 # x\r\n"
                                      "v 0 1 0\r\nv 0 0 1\r\nvt 0 0\r\nvn 0 0 1\r\ns off\r\n"
                                      "f 1/1/1 3/1/1 2/1/1\r\nf -4 -3 -1\r\nf 1//1 4//1 3//1\r\nf 2/1 3/1 4/1\r\n");
    EXPECT_EQ(loadMesh(dir + "/exporters.obj").triangles.size(), 4u);

    // ASCII STL cut after a complete facet: without "endsolid" it would load as a smaller mesh.
    const std::string stl = boxStlAscii();
    writeText(dir + "/cut.stl", stl.substr(0, stl.find("endfacet", stl.size() / 2) + 9));
    expectFormatError(dir + "/cut.stl", "endsolid");
}

TEST(MeshIo, ShippedGeneratedMeshesAreClosedAndExact)
{
    // data/meshes is written by sdfmeshgen (see its README); the bakes' exact-SDF tests rely
    // on these properties.
    const TriMesh sphere = loadMesh(test::sourceDir() + "/data/meshes/uv-sphere.obj");
    const MeshReport rs = validateMesh(sphere);
    EXPECT_EQ(rs.triangles, 3968u);
    EXPECT_EQ(rs.vertices, 1986u);
    EXPECT_TRUE(rs.isWatertight()) << rs.summary();
    EXPECT_EQ(rs.degenerateTriangles, 0u);
    EXPECT_GT(signedVolume(sphere), 0.52);
    EXPECT_LT(signedVolume(sphere), 4.0 / 3.0 * M_PI * 0.125);
    for (const Vec3f& p : sphere.positions) ASSERT_NEAR(length(p), 0.5f, 1e-6f);

    const TriMesh box = loadMesh(test::sourceDir() + "/data/meshes/box.obj");
    const MeshReport rb = validateMesh(box);
    EXPECT_EQ(rb.triangles, 416u);
    EXPECT_EQ(rb.vertices, 210u);
    EXPECT_TRUE(rb.isWatertight()) << rb.summary();
    EXPECT_EQ(rb.degenerateTriangles, 0u);
    EXPECT_NEAR(signedVolume(box), 0.8 * 0.6 * 0.4, 1e-6);
    const BBox3f b = box.bounds();
    EXPECT_EQ(b.min, Vec3f(-0.4f, -0.3f, -0.2f));
    EXPECT_EQ(b.max, Vec3f(0.4f, 0.3f, 0.2f));
    // Every vertex is on the surface: one coordinate at +-half extent.
    for (const Vec3f& p : box.positions) {
        const bool onFace = std::abs(p.x) == 0.4f || std::abs(p.y) == 0.3f || std::abs(p.z) == 0.2f;
        ASSERT_TRUE(onFace) << p.x << " " << p.y << " " << p.z;
    }
}

#ifdef SDFMESHGEN_EXE
TEST(MeshIo, ShippedMeshesAreWhatTheReadmeCommandsWrite)
{
    // Runs every `build/tools/sdfmeshgen/sdfmeshgen ... -o data/meshes/NAME` line of the README
    // with the freshly built tool and output in the scratch folder, and compares the bytes.
    const std::string dir = test::scratchDir("mesh_io_meshgen");
    const std::string readme = readBytes(test::sourceDir() + "/data/meshes/README.md");
    const std::string prefix = "`build/tools/sdfmeshgen/sdfmeshgen ";
    std::size_t commands = 0;
    for (std::size_t at = readme.find(prefix); at != std::string::npos; at = readme.find(prefix, at + 1)) {
        const std::size_t end = readme.find('`', at + 1);
        std::string args = readme.substr(at + prefix.size(), end - at - prefix.size());
        const std::size_t out = args.find("-o data/meshes/");
        ASSERT_NE(out, std::string::npos) << args;
        const std::string name = args.substr(out + 15, args.find(' ', out + 3) - out - 15);
        args.replace(out, 15 + name.size(), "-q -o '" + dir + "/" + name + "'");
        SCOPED_TRACE(args);
        ASSERT_EQ(std::system((std::string("'") + SDFMESHGEN_EXE + "' " + args).c_str()), 0);
        EXPECT_TRUE(readBytes(dir + "/" + name) == readBytes(test::sourceDir() + "/data/meshes/" + name))
            << name << " differs from what its README command writes";
        ++commands;
    }
    EXPECT_EQ(commands, 2u);
}
#endif

TEST(MeshIo, EveryTruncationAndByteFlipIsHandled)
{
    // The robustness sweep: cut each format at many lengths and corrupt single bytes. Each
    // load must either succeed with a valid mesh or throw FormatError naming the path; an
    // abort or any other exception fails the test.
    const std::string dir = test::scratchDir("mesh_io_sweep");
    const auto scene = makeScene(boxMesh(), {aiMatrix4x4()});
    exportScene(*scene, "stlb", dir + "/ref.stl");
    exportScene(*scene, "plyb", dir + "/ref.ply");
    exportScene(*scene, "glb2", dir + "/ref.glb");
    const std::vector<std::pair<std::string, std::string>> files = {
        {"stl", readBytes(dir + "/ref.stl")}, {"ply", readBytes(dir + "/ref.ply")},
        {"glb", readBytes(dir + "/ref.glb")}, {"obj", boxObj()},
        {"off", boxOff()},                    {"ply", boxPlyAscii()},
        {"stl", boxStlAscii()}};
    std::mt19937 rng(3);
    std::size_t loads = 0;
    for (std::size_t f = 0; f < files.size(); ++f) {
        const auto& [ext, bytes] = files[f];
        std::vector<std::string> variants;
        for (std::size_t n = 1; n < bytes.size(); n += 1 + bytes.size() / 97) variants.push_back(bytes.substr(0, n));
        for (int i = 0; i < 60; ++i) {
            std::string b = bytes;
            b[rng() % b.size()] = char(rng() & 0xff);
            variants.push_back(b);
        }
        for (std::size_t v = 0; v < variants.size(); ++v) {
            const std::string path = dir + "/v" + std::to_string(f) + "_" + std::to_string(v) + "." + ext;
            writeText(path, variants[v]);
            try {
                const TriMesh m = loadMesh(path);
                EXPECT_FALSE(validateMesh(m).hasErrors()) << path;
            } catch (const FormatError& e) {
                EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
            } catch (const std::exception& e) {
                ADD_FAILURE() << path << ": unexpected exception: " << e.what();
            }
            fs::remove(path);
            ++loads;
        }
    }
    EXPECT_GT(loads, 1000u);
}

#endif // !SDFCLOTH_TEST_SHARED_MESHES

#if SDFCLOTH_TEST_SHARED_MESHES

// ---- the team's shared meshes (../shared/data/meshes) ------------------------------------

namespace {

struct TableRow {
    std::size_t vertices = 0, triangles = 0, boundaryEdges = 0, nonManifoldEdges = 0;
    BBox3f bbox;
};

/// The table of SOURCES.md: "| file | vertices | triangles | boundary | non-manifold | bbox | why |".
std::map<std::string, TableRow> readSourcesTable(const std::string& path)
{
    std::map<std::string, TableRow> rows;
    std::istringstream in(readBytes(path));
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, '|')) cells.push_back(cell);
        if (cells.size() < 7) continue;
        std::string name = cells[1];
        name.erase(0, name.find_first_not_of(' '));
        name.erase(name.find_last_not_of(' ') + 1);
        if (name.size() < 5 || name.substr(name.size() - 4) != ".obj") continue;
        TableRow r;
        r.vertices = std::stoul(cells[2]);
        r.triangles = std::stoul(cells[3]);
        r.boundaryEdges = std::stoul(cells[4]);
        r.nonManifoldEdges = std::stoul(cells[5]);
        // "(x,y,z) – (x,y,z)"
        const std::string& b = cells[6];
        const std::size_t o1 = b.find('('), o2 = b.find('(', o1 + 1);
        EXPECT_EQ(std::sscanf(b.c_str() + o1, "(%f,%f,%f)", &r.bbox.min.x, &r.bbox.min.y, &r.bbox.min.z), 3) << b;
        EXPECT_EQ(std::sscanf(b.c_str() + o2, "(%f,%f,%f)", &r.bbox.max.x, &r.bbox.max.y, &r.bbox.max.z), 3) << b;
        rows[name] = r;
    }
    return rows;
}

/// A deliberately naive OBJ reader (v and f lines, strtof, fans, no welding, file indices as
/// they are): the way SOURCES.md counted, independent of assimp.
TriMesh readObjVerbatim(const std::string& path)
{
    TriMesh m;
    std::istringstream in(readBytes(path));
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0) {
            char* end = nullptr;
            Vec3f p;
            p.x = std::strtof(line.c_str() + 2, &end);
            p.y = std::strtof(end, &end);
            p.z = std::strtof(end, &end);
            m.positions.push_back(p);
        } else if (line.rfind("f ", 0) == 0) {
            std::istringstream ss(line.substr(2));
            std::vector<std::uint32_t> idx;
            std::string tok;
            while (ss >> tok) idx.push_back(std::uint32_t(std::stoul(tok) - 1)); // "7/3/1" -> 7
            for (std::size_t k = 1; k + 1 < idx.size(); ++k) m.triangles.push_back({idx[0], idx[k], idx[k + 1]});
        }
    }
    return m;
}

/// What loadMesh() gives after welding, measured and pinned. It differs from the table only
/// where the file repeats positions or has unused vertices (the table counts file vertices):
///  - stanford-bunny: 1113 of its 35947 `v` lines are used by no face and are dropped.
///  - suzanne: 2 positions appear twice; welding them changes no edge count.
///  - teapot: the Newell patches repeat 403 positions along their seams; welding closes 876 of
///    the 1036 boundary edges, leaving the 160 of the open rims (lid, spout, handle, base).
///  - ogre: 9 repeated positions; welding closes 36 of its 236 boundary edges.
struct Welded {
    std::size_t vertices, boundaryEdges, nonManifoldEdges, degenerateTriangles;
};
const std::map<std::string, Welded> kWelded = {
    {"cow.obj", {2903, 0, 0, 0}},          {"fandisk.obj", {6475, 0, 0, 0}},
    {"ogre.obj", {62185, 200, 0, 4}},      {"rocker-arm.obj", {10044, 0, 0, 0}},
    {"spot.obj", {2930, 0, 0, 0}},         {"stanford-bunny.obj", {34834, 223, 0, 0}},
    {"suzanne.obj", {505, 42, 1, 0}},      {"teapot.obj", {3241, 160, 0, 0}},
};

/// |a - b| within `ulps` units in the last place of b.
bool nearUlps(float a, float b, int ulps)
{
    const float ulp = std::nextafter(std::abs(b), INFINITY) - std::abs(b);
    return std::abs(a - b) <= float(ulps) * ulp;
}

} // namespace

TEST(MeshIoShared, TableOfSourcesMatchesEveryFile)
{
    SDFCLOTH_REQUIRE_SHARED();
    const auto table = readSourcesTable(test::sharedMesh("SOURCES.md"));
    std::set<std::string> files;
    for (const auto& e : fs::directory_iterator(test::sharedMeshDir())) {
        if (e.path().extension() == ".obj") files.insert(e.path().filename().string());
    }
    std::set<std::string> listed;
    for (const auto& [name, row] : table) listed.insert(name);
    EXPECT_EQ(files, listed);
    std::set<std::string> pinned;
    for (const auto& [name, w] : kWelded) pinned.insert(name);
    EXPECT_EQ(files, pinned) << "a shared mesh was added or removed: pin its welded counts here";
}

TEST(MeshIoShared, ValidateMatchesTheTableOnFileIndices)
{
    SDFCLOTH_REQUIRE_SHARED();
    for (const auto& [name, row] : readSourcesTable(test::sharedMesh("SOURCES.md"))) {
        SCOPED_TRACE(name);
        const MeshReport r = validateMesh(readObjVerbatim(test::sharedMesh(name)));
        EXPECT_EQ(r.vertices, row.vertices);
        EXPECT_EQ(r.triangles, row.triangles);
        EXPECT_EQ(r.boundaryEdges, row.boundaryEdges);
        EXPECT_EQ(r.nonManifoldEdges, row.nonManifoldEdges);
        EXPECT_EQ(r.outOfRangeTriangles, 0u);
        EXPECT_EQ(r.nonFiniteVertices, 0u);
    }
}

TEST(MeshIoShared, EveryMeshLoads)
{
    SDFCLOTH_REQUIRE_SHARED();
    for (const auto& [name, row] : readSourcesTable(test::sharedMesh("SOURCES.md"))) {
        SCOPED_TRACE(name);
        const std::string path = test::sharedMesh(name);
        TriMesh m;
        ASSERT_NO_THROW(m = loadMesh(path));
        const MeshReport r = validateMesh(m);
        EXPECT_EQ(r.triangles, row.triangles);
        ASSERT_TRUE(kWelded.count(name));
        const Welded& w = kWelded.at(name);
        EXPECT_EQ(r.vertices, w.vertices);
        EXPECT_EQ(r.boundaryEdges, w.boundaryEdges);
        EXPECT_EQ(r.nonManifoldEdges, w.nonManifoldEdges);
        EXPECT_EQ(r.degenerateTriangles, w.degenerateTriangles);
        EXPECT_EQ(r.inconsistentEdges, 0u);
        EXPECT_EQ(r.isWatertight(), row.boundaryEdges == 0 && row.nonManifoldEdges == 0) << r.summary();
        EXPECT_LE(r.vertices, row.vertices); // welding and dropping unused vertices only remove

        // Same triangles, same order, same corners as the file says (assimp's float parser
        // may be one ulp off a correctly rounded one).
        const TriMesh raw = readObjVerbatim(path);
        ASSERT_EQ(m.triangleCount(), raw.triangleCount());
        std::size_t off = 0;
        for (std::size_t t = 0; t < raw.triangles.size(); ++t) {
            for (int k = 0; k < 3; ++k) {
                const Vec3f a = m.positions[m.triangles[t][k]], b = raw.positions[raw.triangles[t][k]];
                for (int c = 0; c < 3; ++c) off += !nearUlps(a[c], b[c], 1);
            }
        }
        EXPECT_EQ(off, 0u) << "coordinates more than 1 ulp from the file's values";

        const BBox3f b = m.bounds();
        const Vec3f ext = row.bbox.extent();
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(b.min[c], row.bbox.min[c], 0.01f * ext[c]) << "axis " << c;
            EXPECT_NEAR(b.max[c], row.bbox.max[c], 0.01f * ext[c]) << "axis " << c;
        }
    }
}

TEST(MeshIoShared, EveryFormatGivesTheSameMesh)
{
    // A real mesh through every format assimp can write: same triangles, same welded vertices.
    SDFCLOTH_REQUIRE_SHARED();
    const std::string dir = test::scratchDir("mesh_io_shared_formats");
    for (const char* name : {"stanford-bunny.obj", "teapot.obj"}) {
        const TriMesh ref = loadMesh(test::sharedMesh(name));
        const MeshReport want = validateMesh(ref);
        const auto scene = makeScene(ref, {aiMatrix4x4()});
        const std::pair<const char*, const char*> formats[] = {
            {"stlb", "stl"}, {"stl", "stl"}, {"plyb", "ply"}, {"ply", "ply"}, {"glb2", "glb"}, {"objnomtl", "obj"}};
        for (const auto& [id, ext] : formats) {
            const std::string path = dir + "/" + name + "." + id + "." + ext;
            exportScene(*scene, id, path);
            SCOPED_TRACE(path);
            TriMesh m;
            ASSERT_NO_THROW(m = loadMesh(path));
            const MeshReport r = validateMesh(m);
            EXPECT_EQ(r.triangles, want.triangles);
            EXPECT_EQ(r.vertices, want.vertices);
            EXPECT_EQ(r.boundaryEdges, want.boundaryEdges);
            EXPECT_EQ(r.nonManifoldEdges, want.nonManifoldEdges);
            EXPECT_EQ(r.inconsistentEdges, want.inconsistentEdges);
            // Binary formats carry the floats; text ones go through printf and fast_atof.
            const int ulps = std::string(id) == "stlb" || std::string(id) == "plyb" || std::string(id) == "glb2" ? 0 : 1;
            std::size_t off = 0;
            for (std::size_t t = 0; t < ref.triangles.size() && t < m.triangles.size(); ++t) {
                for (int k = 0; k < 3; ++k) {
                    const Vec3f a = m.positions[m.triangles[t][k]], b = ref.positions[ref.triangles[t][k]];
                    for (int c = 0; c < 3; ++c) off += !(a[c] == b[c] || nearUlps(a[c], b[c], ulps));
                }
            }
            EXPECT_EQ(off, 0u);
        }
    }
}

#endif // SDFCLOTH_TEST_SHARED_MESHES
