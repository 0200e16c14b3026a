// sdfmeshgen: write closed, outward-oriented, watertight test meshes as OBJ.
//
//   sdfmeshgen uv-sphere -o sphere.obj --radius 0.5 --rings 32 --segments 64 --center 0 0 0
//   sdfmeshgen box -o box.obj --half-extents 0.4 0.3 0.2 --divisions 8 6 4 --center 0 0 0
//
// Every mesh is checked with validateMesh() before it is written: watertight, no degenerate
// triangles, positive enclosed volume (counter-clockwise seen from outside). Vertices are
// shared between neighbouring triangles by index, so the files need no welding.
//
// Exit codes: 0 ok, 1 bad values or write failure, 2 bad usage, 3 internal error (the
// generated mesh failed its own check; nothing is written).
#include "cli_common.h"

#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/mesh/validate.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/version.h>

#include <CLI/CLI.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {

/// Meshes larger than this are refused: a typo in --rings should not fill the disk.
constexpr double kMaxTriangles = 50e6;
constexpr int kExitInternal = 3;

struct Common {
    std::string output;
    std::array<double, 3> center{0, 0, 0};
    bool quiet = false;
};

Vec3f toVec3f(double x, double y, double z) { return {float(x), float(y), float(z)}; }

/// cos and sin of k/n of a full turn, reduced to the first half-quadrant so that the results
/// are exact (0, +-1) at quarter turns and mirror-symmetric: the sphere's equator lies exactly
/// at z = 0 and its vertices are symmetric under x -> -x, y -> -y, z -> -z.
std::array<double, 2> cosSinTurn(long k, long n)
{
    const double halfPi = 2.0 * std::atan(1.0);
    k %= n;
    const long m = 4 * k;     // the angle in units of a quarter turn / n
    const long q = m / n;     // whole quarter turns
    const long r = m % n;     // the rest, in [0, n)
    double c, s;
    if (2 * r <= n) {
        c = std::cos(halfPi * double(r) / double(n));
        s = std::sin(halfPi * double(r) / double(n));
    } else { // mirror about the diagonal: evaluate the smaller complementary angle
        c = std::sin(halfPi * double(n - r) / double(n));
        s = std::cos(halfPi * double(n - r) / double(n));
    }
    switch (q) {
    case 0: return {c, s};
    case 1: return {-s, c};
    case 2: return {-c, -s};
    default: return {s, -c};
    }
}

/// UV sphere with poles on the z axis.
///   rings:    latitude bands from pole to pole (>= 2); rings - 1 rings of vertices between the poles
///   segments: vertices per ring (>= 3)
/// V = 2 + (rings - 1) * segments, T = 2 * segments * (rings - 1) = 2V - 4.
/// Positions are computed in double and rounded once to float.
TriMesh uvSphere(double radius, int rings, int segments, const std::array<double, 3>& c)
{
    if (!(radius > 0) || !std::isfinite(radius)) throw ValueError("--radius must be a positive number");
    if (rings < 2) throw ValueError("--rings must be at least 2");
    if (segments < 3) throw ValueError("--segments must be at least 3");
    if (2.0 * segments * (rings - 1) > kMaxTriangles) throw ValueError("more than 50 M triangles requested");

    TriMesh m;
    m.positions.push_back(toVec3f(c[0], c[1], c[2] + radius)); // 0: north pole
    for (int i = 1; i < rings; ++i) {
        const auto [cosTheta, sinTheta] = cosSinTurn(i, 2L * rings); // theta = pi i / rings, from +z
        for (int j = 0; j < segments; ++j) {
            const auto [cosPhi, sinPhi] = cosSinTurn(j, segments);
            m.positions.push_back(toVec3f(c[0] + radius * sinTheta * cosPhi, c[1] + radius * sinTheta * sinPhi,
                                          c[2] + radius * cosTheta));
        }
    }
    const std::uint32_t south = std::uint32_t(m.positions.size());
    m.positions.push_back(toVec3f(c[0], c[1], c[2] - radius));

    // Vertex j of ring i (1-based rings), wrapping around in j.
    const auto at = [segments](int i, int j) {
        return std::uint32_t(1 + (i - 1) * segments + (j % segments));
    };
    // Seen from outside, phi grows counter-clockwise around +z and theta grows downwards.
    for (int j = 0; j < segments; ++j) m.triangles.push_back({0, at(1, j), at(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t a = at(i, j), b = at(i + 1, j), cc = at(i + 1, j + 1), d = at(i, j + 1);
            m.triangles.push_back({a, b, cc});
            m.triangles.push_back({a, cc, d});
        }
    }
    for (int j = 0; j < segments; ++j) m.triangles.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
    return m;
}

/// Axis-aligned box: centre +- half extents, each face a grid of divisions[b] x divisions[c]
/// quads (b, c its two in-plane axes), each quad two triangles. Grid points are keyed by their
/// integer lattice coordinates, so faces share their edge and corner vertices exactly.
/// V = T/2 + 2, T = 4 * (ny*nz + nx*nz + nx*ny).
TriMesh box(const std::array<double, 3>& half, const std::array<int, 3>& n, const std::array<double, 3>& c)
{
    for (int a = 0; a < 3; ++a) {
        if (!(half[a] > 0) || !std::isfinite(half[a])) throw ValueError("--half-extents must be positive numbers");
        if (n[a] < 1) throw ValueError("--divisions must be at least 1");
    }
    if (4.0 * (double(n[1]) * n[2] + double(n[0]) * n[2] + double(n[0]) * n[1]) > kMaxTriangles) {
        throw ValueError("more than 50 M triangles requested");
    }

    TriMesh m;
    std::map<std::array<int, 3>, std::uint32_t> index; // ordered: deterministic numbering
    const auto vertex = [&](const std::array<int, 3>& g) {
        const auto [it, inserted] = index.emplace(g, std::uint32_t(m.positions.size()));
        if (inserted) {
            double p[3];
            for (int a = 0; a < 3; ++a) p[a] = c[a] + half[a] * (2.0 * g[a] / n[a] - 1.0);
            m.positions.push_back(toVec3f(p[0], p[1], p[2]));
        }
        return it->second;
    };
    for (int a = 0; a < 3; ++a) {
        // (a, b, cc) cyclic, so e_b x e_cc = e_a: corners in (b, cc) order are counter-clockwise
        // seen from +a, and reversed for the -a face.
        const int b = (a + 1) % 3, cc = (a + 2) % 3;
        for (int side = 0; side < 2; ++side) {
            for (int u = 0; u < n[b]; ++u) {
                for (int v = 0; v < n[cc]; ++v) {
                    std::array<std::array<int, 3>, 4> q;
                    const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
                    for (int k = 0; k < 4; ++k) {
                        q[k][a] = side ? n[a] : 0;
                        q[k][b] = u + du[k];
                        q[k][cc] = v + dv[k];
                    }
                    std::uint32_t i[4];
                    for (int k = 0; k < 4; ++k) i[k] = vertex(q[k]);
                    if (side) {
                        m.triangles.push_back({i[0], i[1], i[2]});
                        m.triangles.push_back({i[0], i[2], i[3]});
                    } else {
                        m.triangles.push_back({i[0], i[2], i[1]});
                        m.triangles.push_back({i[0], i[3], i[2]});
                    }
                }
            }
        }
    }
    return m;
}

double signedVolume(const TriMesh& m)
{
    double v = 0;
    for (const Tri& t : m.triangles) {
        const Vec3f &p = m.positions[t[0]], &q = m.positions[t[1]], &r = m.positions[t[2]];
        v += double(p.x) * (double(q.y) * r.z - double(q.z) * r.y) -
             double(p.y) * (double(q.x) * r.z - double(q.z) * r.x) +
             double(p.z) * (double(q.x) * r.y - double(q.y) * r.x);
    }
    return v / 6.0;
}

/// Refuses to write anything that is not what this tool promises (a bug, not bad input).
int checkAndWrite(const TriMesh& mesh, const Common& o)
{
    const MeshReport r = validateMesh(mesh);
    const double volume = signedVolume(mesh);
    if (!r.isWatertight() || r.degenerateTriangles > 0 || !(volume > 0)) {
        std::fprintf(stderr, "sdfmeshgen: internal error: generated mesh is not closed and outward:\n%s\n"
                             "signed volume %.9g\n", r.summary().c_str(), volume);
        return kExitInternal;
    }
    saveMeshObj(o.output, mesh);
    if (!o.quiet) {
        std::printf("%s: %zu triangles, %zu vertices, watertight, volume %.6g\n", o.output.c_str(), r.triangles,
                    r.vertices, volume);
    }
    return cli::kExitOk;
}

void addCommon(CLI::App& cmd, Common& o)
{
    cmd.add_option("-o,--output", o.output, "Output .obj (written atomically)")->required();
    cmd.add_option("--center,--centre", o.center, "Centre x y z (world units; default 0 0 0)");
    cmd.add_flag("-q,--quiet", o.quiet, "No summary line");
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app{"sdfmeshgen: write closed, outward-oriented, watertight test meshes as OBJ"};
    app.set_version_flag("--version", std::string("sdfmeshgen ") + SDFCLOTH_VERSION_STRING);
    app.require_subcommand(1);

    Common sphereOpts;
    double radius = 0.5;
    int rings = 32, segments = 64;
    CLI::App* sphere = app.add_subcommand("uv-sphere", "Latitude/longitude sphere, poles on the z axis");
    addCommon(*sphere, sphereOpts);
    sphere->add_option("--radius", radius, "Radius (world units; default 0.5)");
    sphere->add_option("--rings", rings, "Latitude bands pole to pole (default 32)");
    sphere->add_option("--segments", segments, "Vertices around each ring (default 64)");

    Common boxOpts;
    std::array<double, 3> half{0.5, 0.5, 0.5};
    std::vector<int> divisions{8};
    CLI::App* boxCmd = app.add_subcommand("box", "Axis-aligned box, each face an even grid of triangle pairs");
    addCommon(*boxCmd, boxOpts);
    boxCmd->add_option("--half-extents", half, "Half extents x y z (world units; default 0.5 0.5 0.5)");
    boxCmd->add_option("--divisions", divisions, "Grid cells along x y z, or one count for all (default 8)")
        ->expected(1, 3);

    try {
        app.parse(argc, argv);
        if (divisions.size() == 2) throw CLI::ValidationError("--divisions", "give one count or three");
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? cli::kExitOk : cli::kExitUsage;
    }

    return cli::runGuarded("sdfmeshgen", [&] {
        if (sphere->parsed()) return checkAndWrite(uvSphere(radius, rings, segments, sphereOpts.center), sphereOpts);
        const std::array<int, 3> n = divisions.size() == 3 ? std::array<int, 3>{divisions[0], divisions[1], divisions[2]}
                                                           : std::array<int, 3>{divisions[0], divisions[0], divisions[0]};
        return checkAndWrite(box(half, n, boxOpts.center), boxOpts);
    });
}
