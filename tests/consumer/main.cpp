// Links the *installed* libsdfcloth: bakes a cube built in code and queries it, runs an
// inline constraint kernel of the installed headers, and steps a scene's Run.
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/version.h>

#include <cmath>
#include <cstdio>

int main()
{
    using namespace sdfcloth;
    TriMesh cube;
    for (int i = 0; i < 8; ++i) cube.positions.push_back({float(i & 1) - 0.5f, float((i >> 1) & 1) - 0.5f, float((i >> 2) & 1) - 0.5f});
    // Outward-oriented faces of the unit cube (vertex i has bits x=1, y=2, z=4).
    const unsigned f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : f) {
        cube.triangles.push_back({q[0], q[1], q[2]});
        cube.triangles.push_back({q[0], q[2], q[3]});
    }
    BakeSettings s;
    s.resolution = 32;
    const BakeResult r = bakeMesh(cube, s);
    const VdbSdf sdf(r.grid);
    const BoxSdf exact({0, 0, 0}, {0.5f, 0.5f, 0.5f});
    const Vec3f p{0.1f, 0.55f, -0.2f}; // 1.6 voxels out: inside the 3-voxel band
    const float a = sdf.wsValue(p), b = exact.wsValue(p);
    std::printf("sdfcloth %s consumer: sign %s, phi %.5f (exact %.5f)\n", SDFCLOTH_VERSION_STRING, toString(r.signUsed), a, b);
    // The inline constraint kernels compile and link from the installed header: a pair 10%
    // too long, both ends free, meets halfway.
    const Correction2 d = distanceCorrection({0, 0, 0}, {1.1f, 0, 0}, 1.f, 1.f, 1.f, 0.f, 0.01f);
    const bool kernelOk = std::fabs(d.dx0.x - 0.05f) < 1e-6f && std::fabs(d.dx1.x + 0.05f) < 1e-6f;
    // A scene's Run: a small cloth falls onto a sphere for 5 frames.
    Run run(parseScene(R"({"frames": 5, "cloth": {"rectangle": {"columns": 5, "rows": 5, "center": [0, 0.4, 0]}},
                           "effects": {"gravity": {}, "stretch": {},
                                       "colliders": [{"sdf": {"sphere": {"radius": 0.3}}}]}})",
                       "", "consumer.json"));
    while (run.frame() < run.scene().frames) run.step();
    run.throwIfNotFinite();
    const bool runOk = run.frame() == 5 && run.simulation().state.x[12].y < 0.4f;
    return (r.signUsed == SignMethod::FloodFill && std::fabs(a - b) < 0.1f * float(r.voxelSize) && kernelOk && runOk) ? 0
                                                                                                                  : 1;
}
