#include <sdfcloth/io/frame_writer.h>

#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace sdfcloth {

const char* toString(OutputFormat f) { return f == OutputFormat::Obj ? "obj" : "ply"; }

namespace {

void checkInputs(const std::string& path, const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles)
{
    const std::size_t n = positions.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (!isFinite(positions[i])) {
            throw ValueError(path + ": vertex " + std::to_string(i) + " is not finite (NaN or inf)");
        }
    }
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        for (std::uint32_t v : triangles[t]) {
            if (v >= n) {
                throw ValueError(path + ": triangle " + std::to_string(t) + " has vertex index " +
                                 std::to_string(v) + " (only " + std::to_string(n) + " vertices)");
            }
        }
    }
}

/// Writes `bytes` to a fresh file at `temp`; IoError naming `path` on any failure.
void writeBytes(const std::string& path, const std::string& temp, const std::string& bytes)
{
    std::FILE* f = std::fopen(temp.c_str(), "wb");
    if (!f) throw IoError(path + ": cannot create '" + temp + "': " + std::strerror(errno));
    const std::size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
    const int err = errno;
    const bool ok = written == bytes.size() && std::ferror(f) == 0;
    if (std::fclose(f) != 0 || !ok) {
        throw IoError(path + ": write failed: " + std::strerror(ok ? errno : err));
    }
}

void appendU32LE(std::string& out, std::uint32_t v)
{
    const char b[4] = {char(v & 0xffu), char((v >> 8) & 0xffu), char((v >> 16) & 0xffu), char((v >> 24) & 0xffu)};
    out.append(b, 4);
}

void appendF32LE(std::string& out, float f)
{
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    appendU32LE(out, u);
}

} // namespace

std::vector<Vec3f> computeVertexNormals(const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles)
{
    const std::size_t n = positions.size();
    std::vector<double> acc(3 * n, 0.0);
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const Tri& tri = triangles[t];
        for (std::uint32_t v : tri) {
            if (v >= n) {
                throw ValueError("computeVertexNormals: triangle " + std::to_string(t) + " has vertex index " +
                                 std::to_string(v) + " (only " + std::to_string(n) + " vertices)");
            }
        }
        const Vec3f& a = positions[tri[0]];
        const Vec3f& b = positions[tri[1]];
        const Vec3f& c = positions[tri[2]];
        const double e1[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
        const double e2[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
        // Twice the area times the unit normal: summing these weights each face by its area.
        const double nx = e1[1] * e2[2] - e1[2] * e2[1];
        const double ny = e1[2] * e2[0] - e1[0] * e2[2];
        const double nz = e1[0] * e2[1] - e1[1] * e2[0];
        for (std::uint32_t v : tri) {
            acc[3 * v] += nx;
            acc[3 * v + 1] += ny;
            acc[3 * v + 2] += nz;
        }
    }
    std::vector<Vec3f> normals(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double x = acc[3 * i], y = acc[3 * i + 1], z = acc[3 * i + 2];
        const double l = std::sqrt(x * x + y * y + z * z);
        normals[i] = (l > 0.0 && std::isfinite(l)) ? Vec3f{float(x / l), float(y / l), float(z / l)}
                                                   : Vec3f{0.f, 0.f, 1.f};
    }
    return normals;
}

void writeFrameObj(const std::string& path, const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles)
{
    checkInputs(path, positions, triangles);
    const std::vector<Vec3f> normals = computeVertexNormals(positions, triangles);
    std::string out;
    out.reserve(positions.size() * 80 + triangles.size() * 40 + 64);
    char line[160];
    std::snprintf(line, sizeof line, "# sdfcloth frame: %zu vertices, %zu triangles\n", positions.size(),
                  triangles.size());
    out += line;
    // %.9g: nine significant digits are enough for any float to read back bit-exact.
    for (const Vec3f& p : positions) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", double(p.x), double(p.y), double(p.z));
        out += line;
    }
    for (const Vec3f& nv : normals) {
        std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", double(nv.x), double(nv.y), double(nv.z));
        out += line;
    }
    for (const Tri& t : triangles) {
        const unsigned long a = t[0] + 1ul, b = t[1] + 1ul, c = t[2] + 1ul;
        std::snprintf(line, sizeof line, "f %lu//%lu %lu//%lu %lu//%lu\n", a, a, b, b, c, c);
        out += line;
    }
    writeFileAtomically(path, [&](const std::string& temp) { writeBytes(path, temp, out); });
}

void writeFramePly(const std::string& path, const std::vector<Vec3f>& positions, const std::vector<Tri>& triangles,
                   const std::vector<Vec3f>* velocities)
{
    checkInputs(path, positions, triangles);
    if (velocities) {
        if (velocities->size() != positions.size()) {
            throw ValueError(path + ": " + std::to_string(velocities->size()) + " velocities for " +
                             std::to_string(positions.size()) + " vertices");
        }
        for (std::size_t i = 0; i < velocities->size(); ++i)
            if (!isFinite((*velocities)[i]))
                throw ValueError(path + ": the velocity of vertex " + std::to_string(i) + " is not finite (NaN or inf)");
    }
    const std::vector<Vec3f> normals = computeVertexNormals(positions, triangles);
    std::string out = "ply\nformat binary_little_endian 1.0\ncomment sdfcloth frame\nelement vertex " +
                      std::to_string(positions.size()) +
                      "\nproperty float x\nproperty float y\nproperty float z\n"
                      "property float nx\nproperty float ny\nproperty float nz\n" +
                      (velocities ? "property float vx\nproperty float vy\nproperty float vz\n" : "") +
                      "element face " + std::to_string(triangles.size()) +
                      "\nproperty list uchar uint vertex_indices\nend_header\n";
    out.reserve(out.size() + positions.size() * (velocities ? 36 : 24) + triangles.size() * 13);
    for (std::size_t i = 0; i < positions.size(); ++i) {
        for (int k = 0; k < 3; ++k) appendF32LE(out, positions[i][k]);
        for (int k = 0; k < 3; ++k) appendF32LE(out, normals[i][k]);
        if (velocities)
            for (int k = 0; k < 3; ++k) appendF32LE(out, (*velocities)[i][k]);
    }
    for (const Tri& t : triangles) {
        out.push_back(char(3));
        for (std::uint32_t v : t) appendU32LE(out, v);
    }
    writeFileAtomically(path, [&](const std::string& temp) { writeBytes(path, temp, out); });
}

void writeFrame(const std::string& path, OutputFormat format, const std::vector<Vec3f>& positions,
                const std::vector<Tri>& triangles, const std::vector<Vec3f>* velocities)
{
    if (format == OutputFormat::Ply) writeFramePly(path, positions, triangles, velocities);
    else writeFrameObj(path, positions, triangles);
}

std::string frameFileName(const std::string& dir, int frameIndex, OutputFormat format)
{
    if (frameIndex < 0) throw ValueError("frameFileName: frame index " + std::to_string(frameIndex) + " is negative");
    char name[64];
    std::snprintf(name, sizeof name, "frame.%04d.%s", frameIndex, format == OutputFormat::Ply ? "ply" : "obj");
    return (std::filesystem::path(dir) / name).string();
}

} // namespace sdfcloth
