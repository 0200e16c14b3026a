#include <sdfcloth/bake/accuracy.h>
#include <sdfcloth/mesh/distance.h>
#include <sdfcloth/mesh/winding_number.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace sdfcloth {
namespace {

/// Uniform in [0, 1) from 53 random bits: the same on every standard library (unlike
/// std::uniform_real_distribution).
double unit(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

} // namespace

BakeAccuracy measureBakeAccuracy(const TriMesh& mesh, openvdb::FloatGrid::ConstPtr grid,
                                 const BakeAccuracySettings& s)
{
    if (!grid) throw ValueError("measureBakeAccuracy: null grid");
    BakeAccuracy acc;
    // The OpenVDB read path: no second (NanoVDB) copy of a possibly large grid just to check it.
    const VdbSdf sdf(grid, {SdfInterpolation::Trilinear, VdbReadPath::OpenVdb});
    const double h = sdf.voxelSize();
    std::mt19937_64 rng(s.seed);

    // ---- surface samples: area-weighted triangle choice, uniform barycentrics ----------------
    std::vector<double> cdf(mesh.triangles.size());
    double total = 0.0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Tri& tri = mesh.triangles[t];
        const Vec3f& a = mesh.positions[tri[0]];
        total += 0.5 * double(length(cross(mesh.positions[tri[1]] - a, mesh.positions[tri[2]] - a)));
        cdf[t] = total;
    }
    std::vector<Vec3f> surface;
    if (total > 0.0) {
        surface.reserve(s.surfaceSamples);
        for (std::size_t n = 0; n < s.surfaceSamples; ++n) {
            const double u = unit(rng) * total;
            const std::size_t t = std::min<std::size_t>(std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                                                        cdf.size() - 1);
            double r1 = unit(rng), r2 = unit(rng);
            if (r1 + r2 > 1.0) r1 = 1.0 - r1, r2 = 1.0 - r2;
            const Tri& tri = mesh.triangles[t];
            const Vec3f& a = mesh.positions[tri[0]];
            surface.push_back(a + (mesh.positions[tri[1]] - a) * float(r1) + (mesh.positions[tri[2]] - a) * float(r2));
        }
    }
    std::vector<float> phi(surface.size());
    sdf.wsSample(surface.data(), surface.size(), phi.data(), nullptr);
    double sumSq = 0.0;
    for (float v : phi) {
        const double e = std::fabs(double(v)) / h;
        acc.surfaceMaxVoxels = std::max(acc.surfaceMaxVoxels, e);
        sumSq += e * e;
    }
    acc.surfaceSamples = surface.size();
    acc.surfaceRmsVoxels = surface.empty() ? 0.0 : std::sqrt(sumSq / double(surface.size()));

    // ---- band samples: a random active voxel, a random point in it ---------------------------
    std::vector<openvdb::Coord> active;
    active.reserve(std::size_t(grid->tree().activeLeafVoxelCount()));
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) active.push_back(it.getCoord());
    }
    if (active.empty()) return acc;
    float exBand = grid->background(), inBand = grid->background();
    if (auto m = grid->getMetadata<openvdb::FloatMetadata>("sdfcloth:exterior_band_voxels")) exBand = float(m->value() * h);
    if (auto m = grid->getMetadata<openvdb::FloatMetadata>("sdfcloth:interior_band_voxels")) inBand = float(m->value() * h);

    // Draw candidates up front (serial, deterministic), evaluate in parallel, then filter in order.
    const std::size_t candidates = s.bandSamples * 2;
    std::vector<Vec3f> pts(candidates);
    for (auto& p : pts) {
        const openvdb::Coord c = active[std::size_t(unit(rng) * double(active.size()))];
        const openvdb::Vec3d w = grid->transform().indexToWorld(
            openvdb::Vec3d(c.x() + unit(rng) - 0.5, c.y() + unit(rng) - 0.5, c.z() + unit(rng) - 0.5));
        p = Vec3f(float(w.x()), float(w.y()), float(w.z()));
    }
    const MeshDistance dist(mesh);
    const FastWindingNumber fwn(mesh);
    std::vector<float> exact(candidates), wn(candidates), gridPhi(candidates);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates, 256), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) exact[i] = dist.closest(pts[i]).distance;
    });
    fwn.evaluate(pts.data(), wn.data(), candidates);
    sdf.wsSample(pts.data(), candidates, gridPhi.data(), nullptr);

    sumSq = 0.0;
    for (std::size_t i = 0; i < candidates && acc.bandSamples < s.bandSamples; ++i) {
        const bool inside = std::fabs(wn[i]) > 0.5f;
        const double limit = (inside ? inBand : exBand) - h;
        if (!(double(exact[i]) <= limit)) continue;
        const double e = std::fabs(std::fabs(double(gridPhi[i])) - double(exact[i])) / h;
        acc.bandMaxVoxels = std::max(acc.bandMaxVoxels, e);
        sumSq += e * e;
        // Points within a tenth of a voxel of the surface may legitimately sit on either side.
        if (exact[i] > 0.1 * h && (gridPhi[i] < 0.f) != inside) ++acc.bandSignErrors;
        ++acc.bandSamples;
    }
    acc.bandRmsVoxels = acc.bandSamples ? std::sqrt(sumSq / double(acc.bandSamples)) : 0.0;
    return acc;
}

} // namespace sdfcloth
