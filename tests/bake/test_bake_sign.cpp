// Inside/outside of open, non-manifold and self-intersecting meshes (../shared/data/meshes):
// the baked grid's sign against a brute-force exact winding number at random bbox points.
#include "util/test_paths.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/mesh/winding_number.h>
#include <sdfcloth/sdf/vdb_sdf.h>

#include <gtest/gtest.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <random>
#include <vector>

using namespace sdfcloth;

namespace {

double signAgreement(const TriMesh& mesh, const openvdb::FloatGrid::Ptr& grid, std::size_t n, unsigned seed)
{
    const BBox3f b = mesh.bounds();
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> ux(b.min.x, b.max.x), uy(b.min.y, b.max.y), uz(b.min.z, b.max.z);
    std::vector<Vec3f> pts(n);
    for (auto& p : pts) p = {ux(rng), uy(rng), uz(rng)};
    std::vector<char> exactInside(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) exactInside[i] = std::fabs(exactWindingNumber(mesh, pts[i])) > 0.5;
    });
    const VdbSdf sdf(grid);
    std::vector<float> phi(n);
    sdf.wsSample(pts.data(), n, phi.data(), nullptr);
    std::size_t agree = 0;
    for (std::size_t i = 0; i < n; ++i) agree += (phi[i] < 0.f) == bool(exactInside[i]);
    return double(agree) / double(n);
}

void checkSign(const std::string& name, int resolution)
{
    SDFCLOTH_REQUIRE_SHARED();
    const TriMesh mesh = loadMesh(test::sharedMesh(name));
    BakeSettings s;
    s.resolution = resolution;
    const BakeResult r = bakeMesh(mesh, s);
    EXPECT_EQ(r.signUsed, SignMethod::WindingNumber) << name << " is not watertight, auto must pick winding";
    const double rate = signAgreement(mesh, r.grid, 10000, 1234);
    s.sign = SignMethod::FloodFill;
    const double floodRate = signAgreement(mesh, bakeMesh(mesh, s).grid, 10000, 1234);
    std::cout << name << " at " << resolution << ": sign agrees with exact winding number on " << 100.0 * rate
              << "% of 10000 bbox points (flood fill: " << 100.0 * floodRate << "%)\n";
    EXPECT_GE(rate, 0.995) << name;
}

} // namespace

TEST(BakeSignShared, StanfordBunnyWithHoles) { checkSign("stanford-bunny.obj", 256); }
TEST(BakeSignShared, TeapotOpenSurfaces) { checkSign("teapot.obj", 256); }
TEST(BakeSignShared, SuzanneNonManifoldSelfIntersecting) { checkSign("suzanne.obj", 256); }
