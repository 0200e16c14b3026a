// Frame files (io/frame_writer.h): OBJ and PLY read back through loadMesh() with the same
// positions and triangles, unit normals, atomic writes, names, and bad input.
#include "util/test_meshes.h"
#include "util/test_paths.h"

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

/// A bent rectangle: non-planar, so normals differ per vertex, and coordinates that are not
/// dyadic (the float -> text -> float path is exercised).
TriMesh bentCloth()
{
    RectangleSettings s;
    s.columns = 7;
    s.rows = 5;
    s.width = 1.3f;
    s.height = 0.7f;
    TriMesh m = makeRectangleMesh(s);
    for (Vec3f& p : m.positions) p.y += 0.1f * std::sin(3.f * p.x) + 0.05f * p.z * p.z;
    return m;
}

std::size_t filesIn(const std::string& dir)
{
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

/// loadMesh welds by position, and assimp may renumber vertices: compare triangle by triangle
/// through positions, and the vertex count.
void expectSameMesh(const TriMesh& expected, const TriMesh& got, float tol)
{
    ASSERT_EQ(got.positions.size(), expected.positions.size());
    ASSERT_EQ(got.triangles.size(), expected.triangles.size());
    for (std::size_t t = 0; t < expected.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const Vec3f& a = expected.positions[expected.triangles[t][k]];
            const Vec3f& b = got.positions[got.triangles[t][k]];
            EXPECT_NEAR(a.x, b.x, tol) << "triangle " << t << " corner " << k;
            EXPECT_NEAR(a.y, b.y, tol) << "triangle " << t << " corner " << k;
            EXPECT_NEAR(a.z, b.z, tol) << "triangle " << t << " corner " << k;
        }
    }
}

} // namespace

TEST(FrameWriter, NormalsAreAreaWeightedAndUnit)
{
    const TriMesh m = bentCloth();
    const std::vector<Vec3f> n = computeVertexNormals(m.positions, m.triangles);
    ASSERT_EQ(n.size(), m.positions.size());
    for (const Vec3f& v : n) EXPECT_NEAR(length(v), 1.f, 1e-6f);

    // Flat, +Y facing rectangle: every normal is +Y.
    const TriMesh flat = makeRectangleMesh(RectangleSettings{});
    for (const Vec3f& v : computeVertexNormals(flat.positions, flat.triangles)) {
        EXPECT_NEAR(v.y, 1.f, 1e-6f);
    }

    // Area weighting: a vertex shared by a large and a tiny triangle leans to the large one.
    const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0.01f}};
    const std::vector<Tri> t = {{0, 1, 2}, {0, 3, 1}}; // normals +z (area 0.5), +y (area 0.005)
    const Vec3f n0 = computeVertexNormals(p, t)[0];
    const float wz = 0.5f, wy = 0.005f;
    EXPECT_NEAR(n0.z, wz / std::sqrt(wz * wz + wy * wy), 1e-6f);
    EXPECT_NEAR(n0.y, wy / std::sqrt(wz * wz + wy * wy), 1e-6f);

    // An unused vertex still gets a unit normal.
    const std::vector<Vec3f> p2 = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
    EXPECT_NEAR(length(computeVertexNormals(p2, {{0, 1, 2}})[3]), 1.f, 1e-6f);
    EXPECT_THROW(computeVertexNormals(p2, {{0, 1, 4}}), ValueError);
}

TEST(FrameWriter, ObjRoundTripsThroughLoadMesh)
{
    const std::string dir = test::scratchDir("frame_obj");
    const TriMesh m = bentCloth();
    const std::string path = frameFileName(dir, 3, OutputFormat::Obj);
    writeFrameObj(path, m.positions, m.triangles);
    EXPECT_EQ(filesIn(dir), 1u); // no temp files left
    expectSameMesh(m, loadMesh(path), 1e-6f);

    // Our own plain reader: positions bit-exact (%.9g), triangles in order.
    const TriMesh plain = test::readObjPlain(path);
    ASSERT_EQ(plain.positions.size(), m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) EXPECT_EQ(plain.positions[i], m.positions[i]) << i;
    EXPECT_EQ(plain.triangles, m.triangles);

    // One vn per v, unit length, equal to computeVertexNormals; faces reference a//a.
    const std::vector<Vec3f> normals = computeVertexNormals(m.positions, m.triangles);
    std::istringstream in(test::readFile(path));
    std::string line;
    std::size_t vn = 0, faces = 0;
    while (std::getline(in, line)) {
        if (line.rfind("vn ", 0) == 0) {
            Vec3f n;
            std::istringstream(line.substr(3)) >> n.x >> n.y >> n.z;
            EXPECT_NEAR(length(n), 1.f, 1e-6f);
            ASSERT_LT(vn, normals.size());
            EXPECT_EQ(n, normals[vn]) << vn;
            ++vn;
        } else if (line.rfind("f ", 0) == 0) {
            const Tri& t = m.triangles[faces++];
            char expect[96];
            std::snprintf(expect, sizeof expect, "f %u//%u %u//%u %u//%u", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1,
                          t[2] + 1, t[2] + 1);
            EXPECT_EQ(line, expect);
        }
    }
    EXPECT_EQ(vn, m.positions.size());
    EXPECT_EQ(faces, m.triangles.size());
}

TEST(FrameWriter, PlyRoundTripsThroughLoadMesh)
{
    const std::string dir = test::scratchDir("frame_ply");
    const TriMesh m = bentCloth();
    const std::string path = frameFileName(dir, 12, OutputFormat::Ply);
    writeFramePly(path, m.positions, m.triangles);
    EXPECT_EQ(filesIn(dir), 1u);
    // Binary floats: exact.
    expectSameMesh(m, loadMesh(path), 0.f);

    // The layout, parsed by hand: header, then V * 6 floats, then T * (uchar 3, 3 uint).
    const std::string bytes = test::readFile(path);
    const std::string endHeader = "end_header\n";
    const std::size_t body = bytes.find(endHeader);
    ASSERT_NE(body, std::string::npos);
    const std::string header = bytes.substr(0, body);
    EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
    EXPECT_NE(header.find("element vertex " + std::to_string(m.positions.size())), std::string::npos);
    EXPECT_NE(header.find("property float nz"), std::string::npos);
    EXPECT_NE(header.find("element face " + std::to_string(m.triangles.size())), std::string::npos);
    EXPECT_NE(header.find("property list uchar uint vertex_indices"), std::string::npos);
    const std::size_t start = body + endHeader.size();
    ASSERT_EQ(bytes.size(), start + m.positions.size() * 24 + m.triangles.size() * 13);
    const auto u32 = [&](std::size_t at) {
        const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
        return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
    };
    const auto f32 = [&](std::size_t at) {
        const std::uint32_t u = u32(at);
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    };
    const std::vector<Vec3f> normals = computeVertexNormals(m.positions, m.triangles);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const std::size_t at = start + 24 * i;
        EXPECT_EQ((Vec3f{f32(at), f32(at + 4), f32(at + 8)}), m.positions[i]) << i;
        const Vec3f n{f32(at + 12), f32(at + 16), f32(at + 20)};
        EXPECT_EQ(n, normals[i]) << i;
        EXPECT_NEAR(length(n), 1.f, 1e-6f);
    }
    const std::size_t faces = start + 24 * m.positions.size();
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const std::size_t at = faces + 13 * t;
        EXPECT_EQ(bytes[at], char(3));
        EXPECT_EQ((Tri{u32(at + 1), u32(at + 5), u32(at + 9)}), m.triangles[t]) << t;
    }
}

TEST(FrameWriter, PlyCarriesVelocitiesAfterTheNormalsWhenGiven)
{
    const std::string dir = test::scratchDir("frame_ply_velocity");
    const TriMesh m = bentCloth();
    std::vector<Vec3f> v(m.positions.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3f{0.5f * float(i), -1.25f, 3e-7f * float(i)};
    const std::string path = frameFileName(dir, 3, OutputFormat::Ply);
    writeFrame(path, OutputFormat::Ply, m.positions, m.triangles, &v);
    expectSameMesh(m, loadMesh(path), 0.f); // readers that know no velocity still read the mesh
    const std::string bytes = test::readFile(path);
    const std::size_t start = bytes.find("end_header\n") + 11;
    const std::string header = bytes.substr(0, start);
    EXPECT_NE(header.find("property float nz\nproperty float vx\nproperty float vy\nproperty float vz\nelement face"),
              std::string::npos)
        << header;
    ASSERT_EQ(bytes.size(), start + m.positions.size() * 36 + m.triangles.size() * 13);
    for (std::size_t i = 0; i < v.size(); ++i) {
        float f[3];
        std::memcpy(f, bytes.data() + start + 36 * i + 24, sizeof f);
        EXPECT_EQ((Vec3f{f[0], f[1], f[2]}), v[i]) << i;
    }
    // Another count, or a non-finite one: nothing written.
    const std::string bad = frameFileName(dir, 4, OutputFormat::Ply);
    std::vector<Vec3f> shortList(v.begin(), v.end() - 1);
    EXPECT_THROW(writeFramePly(bad, m.positions, m.triangles, &shortList), ValueError);
    v[2].y = NAN;
    EXPECT_THROW(writeFramePly(bad, m.positions, m.triangles, &v), ValueError);
    EXPECT_EQ(filesIn(dir), 1u);
    // OBJ has no place for them: the same file as without.
    const std::string a = dir + "/a.obj", b = dir + "/b.obj";
    writeFrame(a, OutputFormat::Obj, m.positions, m.triangles, &shortList);
    writeFrameObj(b, m.positions, m.triangles);
    EXPECT_EQ(test::readFile(a), test::readFile(b));
}

TEST(FrameWriter, Names)
{
    EXPECT_EQ(frameFileName("out", 0, OutputFormat::Obj), "out/frame.0000.obj");
    EXPECT_EQ(frameFileName("out/", 1, OutputFormat::Obj), "out/frame.0001.obj");
    EXPECT_EQ(frameFileName("a/b", 42, OutputFormat::Ply), "a/b/frame.0042.ply");
    EXPECT_EQ(frameFileName("out", 12345, OutputFormat::Ply), "out/frame.12345.ply");
    EXPECT_THROW(frameFileName("out", -1, OutputFormat::Obj), ValueError);
}

TEST(FrameWriter, BadInputWritesNothing)
{
    const std::string dir = test::scratchDir("frame_bad");
    TriMesh m = bentCloth();
    const std::string path = dir + "/frame.0001.obj";
    // A missing folder: IoError, nothing created.
    EXPECT_THROW(writeFrameObj(dir + "/missing/frame.0001.obj", m.positions, m.triangles), IoError);
    // Index out of range, non-finite positions: ValueError, nothing written (no temp file).
    std::vector<Tri> badTris = m.triangles;
    badTris[2][1] = std::uint32_t(m.positions.size());
    EXPECT_THROW(writeFrameObj(path, m.positions, badTris), ValueError);
    EXPECT_THROW(writeFramePly(path, m.positions, badTris), ValueError);
    m.positions[5].y = std::nanf("");
    try {
        writeFrame(path, OutputFormat::Ply, m.positions, m.triangles);
        FAIL() << "no exception";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 5"), std::string::npos) << e.what();
    }
    EXPECT_EQ(filesIn(dir), 0u);

    // An existing frame is replaced whole.
    const TriMesh good = bentCloth();
    writeFrame(path, OutputFormat::Obj, good.positions, good.triangles);
    const std::string before = test::readFile(path);
    EXPECT_THROW(writeFrameObj(path, m.positions, m.triangles), ValueError);
    EXPECT_EQ(test::readFile(path), before);
    EXPECT_EQ(filesIn(dir), 1u);
}
