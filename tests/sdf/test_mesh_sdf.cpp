// MeshSdf against an analytic reference: a box mesh's exact distance is the box's SDF (flat
// faces), so the two must agree to float precision everywhere, inside and out.
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/mesh_sdf.h>
#include <sdfcloth/util/errors.h>

#include "util/random_points.h"
#include "util/test_paths.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace sdfcloth;
using namespace sdfcloth::test;

namespace {

TriMesh boxMesh() { return loadMesh(sourceDir() + "/data/meshes/box.obj"); }
const BoxSdf kBox(Vec3f{0, 0, 0}, Vec3f{0.4f, 0.3f, 0.2f});

} // namespace

TEST(MeshSdf, BoxMeshMatchesTheBoxSdfInsideAndOut)
{
    const MeshSdf sdf(boxMesh());
    std::size_t inside = 0;
    for (const Vec3f& p : randomPoints(5000, 0.8f, 1)) {
        Vec3f g, gRef;
        const float v = sdf.wsValueAndGradient(p, &g);
        const float ref = kBox.wsValueAndGradient(p, &gRef);
        ASSERT_NEAR(v, ref, 2e-6f) << p.x << " " << p.y << " " << p.z;
        EXPECT_NEAR(length(g), 1.f, 1e-5f);
        // Away from the medial surfaces (where the closest face switches) the directions agree.
        if (std::abs(v) > 1e-3f && dot(g, gRef) < 0.999f) {
            Vec3f gp;
            const float e = 1e-3f;
            const bool nearKink = std::abs(kBox.wsValueAndGradient(p + g * e, &gp) - ref - e) > 1e-4f;
            EXPECT_TRUE(nearKink) << "gradient disagrees at " << p.x << " " << p.y << " " << p.z;
        }
        inside += v < 0 ? 1 : 0;
    }
    EXPECT_GT(inside, 200u); // the sample reaches inside (volume ratio ~0.05)
}

TEST(MeshSdf, SurfacePointsGetTheFaceNormalAndZeroDistance)
{
    const MeshSdf sdf(boxMesh());
    Vec3f g;
    EXPECT_NEAR(sdf.wsValueAndGradient({0.1f, 0.3f, 0.05f}, &g), 0.f, 1e-6f);
    EXPECT_NEAR(g.y, 1.f, 1e-5f);
    EXPECT_NEAR(sdf.wsValueAndGradient({-0.4f, 0.1f, -0.1f}, &g), 0.f, 1e-6f);
    EXPECT_NEAR(g.x, -1.f, 1e-5f);
}

TEST(MeshSdf, AHoleDoesNotFlipTheSignAwayFromIt)
{
    TriMesh open = boxMesh();
    // Drop the triangles of the +z face that touch its centre: an open box.
    std::vector<Tri> kept;
    for (const Tri& t : open.triangles) {
        Vec3f c = (open.positions[t[0]] + open.positions[t[1]] + open.positions[t[2]]) * (1.f / 3.f);
        if (c.z > 0.19f && std::abs(c.x) < 0.15f && std::abs(c.y) < 0.1f) continue;
        kept.push_back(t);
    }
    ASSERT_LT(kept.size(), open.triangles.size());
    open.triangles = kept;
    const MeshSdf sdf(open);
    EXPECT_LT(sdf.wsValue({0.f, 0.f, -0.1f}), 0.f);  // inside, away from the hole
    EXPECT_LT(sdf.wsValue({0.3f, -0.2f, 0.0f}), 0.f);
    EXPECT_GT(sdf.wsValue({0.f, 0.f, -0.3f}), 0.f);  // outside below
    EXPECT_GT(sdf.wsValue({0.6f, 0.f, 0.f}), 0.f);
}

TEST(MeshSdf, BatchedQueriesEqualSingleOnes)
{
    const MeshSdf sdf(boxMesh());
    const auto pts = randomPoints(3000, 0.7f, 3);
    std::vector<float> phi(pts.size());
    std::vector<Vec3f> grad(pts.size());
    sdf.wsSample(pts.data(), pts.size(), phi.data(), grad.data());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        Vec3f g;
        ASSERT_EQ(phi[i], sdf.wsValueAndGradient(pts[i], &g));
        ASSERT_EQ(grad[i].x, g.x);
    }
}

TEST(MeshSdf, AMeshWithoutAValidTriangleIsRefused)
{
    TriMesh bad;
    bad.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    bad.triangles = {{0, 1, 2}, {0, 1, 7}};
    EXPECT_THROW(MeshSdf{bad}, ValueError);
    EXPECT_THROW(MeshSdf{TriMesh{}}, ValueError);
}
