#include "util/test_meshes.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <vector>

namespace sdfcloth::test {
namespace {
constexpr double kPi = 3.14159265358979323846;
} // namespace

TriMesh makeTetrahedron()
{
    TriMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return m;
}

TriMesh makeUVSphere(int nu, int nv, float radius, Vec3f center, bool hemisphere)
{
    TriMesh m;
    const int rings = hemisphere ? nv / 2 : nv - 1; // latitude rings below the north pole
    m.positions.push_back(center + Vec3f{0, 0, radius});
    for (int j = 1; j <= rings; ++j) {
        const double th = kPi * j / nv;
        for (int i = 0; i < nu; ++i) {
            const double ph = 2 * kPi * i / nu;
            // The equator exactly at z = 0 so that the hemisphere's rim is planar.
            const double z = (2 * j == nv) ? 0. : std::cos(th);
            m.positions.push_back(center + Vec3f{float(std::sin(th) * std::cos(ph)),
                                                 float(std::sin(th) * std::sin(ph)), float(z)} *
                                               radius);
        }
    }
    auto v = [&](int i, int j) { return std::uint32_t(1 + (j - 1) * nu + (i % nu)); };
    for (int i = 0; i < nu; ++i) m.triangles.push_back({0u, v(i, 1), v(i + 1, 1)});
    for (int j = 1; j < rings; ++j)
        for (int i = 0; i < nu; ++i) {
            m.triangles.push_back({v(i, j), v(i, j + 1), v(i + 1, j + 1)});
            m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i + 1, j)});
        }
    if (!hemisphere) {
        const std::uint32_t s = std::uint32_t(m.positions.size());
        m.positions.push_back(center + Vec3f{0, 0, -radius});
        for (int i = 0; i < nu; ++i) m.triangles.push_back({s, v(i + 1, rings), v(i, rings)});
    }
    return m;
}

TriMesh readObjPlain(const std::string& path)
{
    TriMesh m;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ss(line);
        std::string tag;
        ss >> tag;
        if (tag == "v") {
            Vec3f p;
            ss >> p.x >> p.y >> p.z;
            m.positions.push_back(p);
        } else if (tag == "f") {
            std::vector<std::uint32_t> idx;
            std::string tok;
            while (ss >> tok) {
                const long i = std::stol(tok.substr(0, tok.find('/')));
                idx.push_back(std::uint32_t(i > 0 ? i - 1 : long(m.positions.size()) + i));
            }
            for (std::size_t k = 2; k < idx.size(); ++k) m.triangles.push_back({idx[0], idx[k - 1], idx[k]});
        }
    }
    return m;
}

} // namespace sdfcloth::test
