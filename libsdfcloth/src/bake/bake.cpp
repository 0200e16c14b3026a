// Mesh -> narrow-band level set. The heavy OpenVDB tools (meshToVolume, flood fill, prune) are
// instantiated here and nowhere else; meshToVolume itself comes precompiled from libopenvdb
// (explicit instantiation for util::NullInterrupter, which our interrupter derives from).
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/mesh/winding_number.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/hash.h>
#include <sdfcloth/version.h>

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>
#include <openvdb/util/NullInterrupter.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

namespace sdfcloth {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Forwards OpenVDB's (multi-threaded) interrupt checks to the single-threaded ProgressCallback:
/// only the thread that started the bake calls it, at most every 20 ms; other threads read the
/// sticky "stop" flag.
class BakeInterrupter final : public openvdb::util::NullInterrupter {
public:
    explicit BakeInterrupter(const ProgressCallback& cb) : mCallback(cb), mOwner(std::this_thread::get_id()) {}

    /// Work from here on maps to [base, base + span] of the whole bake.
    void stage(const char* name, float base, float span)
    {
        mStage = name, mBase = base, mSpan = span, mFraction = 0.f;
        report(0.f, /*force=*/true);
    }
    /// fraction in [0,1] of the current stage. Returns true when the bake must stop.
    bool report(float fraction, bool force = false)
    {
        if (mStop.load(std::memory_order_relaxed)) return true;
        if (!mCallback || std::this_thread::get_id() != mOwner) return false;
        const auto now = Clock::now();
        if (!force && now - mLast < std::chrono::milliseconds(20)) return false;
        mLast = now;
        if (!mCallback(mStage, mBase + mSpan * std::fmin(std::fmax(fraction, 0.f), 1.f))) mStop = true;
        return mStop.load();
    }
    bool wasInterrupted(int percent = -1) override
    {
        // OpenVDB mostly calls without a percentage: keep the last one (no backwards jumps).
        if (percent >= 0) mFraction = percent / 100.f;
        return report(mFraction);
    }
    bool stopped() const { return mStop.load(); }
    void throwIfStopped() const
    {
        if (mStop.load()) throw InterruptedError(std::string("bake interrupted during '") + mStage + "'");
    }

private:
    const ProgressCallback& mCallback;
    std::thread::id mOwner;
    const char* mStage = "validate";
    float mBase = 0.f, mSpan = 0.f;
    float mFraction = 0.f; // of the current stage, last reported by OpenVDB (owner thread only)
    Clock::time_point mLast{};
    std::atomic<bool> mStop{false};
};

double surfaceArea(const TriMesh& mesh)
{
    double a = 0.0;
    for (const Tri& t : mesh.triangles) {
        const Vec3f& p0 = mesh.positions[t[0]];
        a += 0.5 * double(length(cross(mesh.positions[t[1]] - p0, mesh.positions[t[2]] - p0)));
    }
    return a;
}

void requireBand(float v, const char* what)
{
    if (!std::isfinite(v) || v < 1.f || v > 1000.f) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s: must be a number of voxels in [1, 1000], got %g", what, double(v));
        throw ValueError(buf);
    }
}

/// Signs the unsigned band with winding numbers (every voxel of every band leaf, active or
/// not), trims it to the two band widths, and signs the inactive space above the leaves (flood
/// fill of internal nodes, then every tile checked against the winding number at its centre:
/// flood fill alone can leak through holes).
void signWithWindingNumbers(openvdb::FloatGrid& grid, const TriMesh& mesh, const BakeSettings& s, double h,
                            BakeInterrupter& interrupter)
{
    using namespace openvdb;
    WindingNumberSettings ws;
    ws.beta = s.windingBeta;
    const FastWindingNumber fwn(mesh, ws);
    const math::Transform& xf = grid.transform();
    const float exBg = float(s.exteriorBandVoxels * h), inBg = float(s.interiorBandVoxels * h);

    tree::LeafManager<FloatTree> leaves(grid.tree());
    const std::size_t leafCount = leaves.leafCount();
    std::atomic<std::size_t> done{0};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leafCount, 8), [&](const tbb::blocked_range<std::size_t>& r) {
        if (interrupter.stopped()) return;
        for (std::size_t n = r.begin(); n != r.end(); ++n) {
            FloatTree::LeafNodeType& leaf = leaves.leaf(n);
            // Every voxel of a band leaf gets its sign here, inactive ones included: OpenVDB's
            // leaf-level flood fill would guess theirs from scan order, which is wrong next to
            // holes and, with asymmetric bands, next to the trimmed side of the surface.
            for (Index pos = 0; pos < FloatTree::LeafNodeType::SIZE; ++pos) {
                const Vec3d w = xf.indexToWorld(leaf.offsetToGlobalCoord(pos));
                const bool inside = fwn.isInside(Vec3f(float(w.x()), float(w.y()), float(w.z())));
                if (!leaf.isValueOn(pos)) {
                    leaf.setValueOnly(pos, inside ? -inBg : exBg);
                    continue;
                }
                const float unsignedDist = leaf.getValue(pos);
                if (inside) {
                    if (unsignedDist >= inBg) leaf.setValueOff(pos, -inBg);
                    else leaf.setValueOnly(pos, -unsignedDist);
                } else if (unsignedDist >= exBg) {
                    leaf.setValueOff(pos, exBg);
                }
            }
        }
        interrupter.report(float(done.fetch_add(r.size()) + r.size()) / float(std::max<std::size_t>(leafCount, 1)));
    });
    interrupter.throwIfStopped();

    // Internal nodes only (minLevel 1): leaves were signed voxel by voxel above.
    tools::signedFloodFillWithValues(grid.tree(), exBg, -inBg, /*threaded=*/true, /*grainSize=*/1, /*minLevel=*/1);
    // Tiles (8^3 voxels and up) far from the surface: flood fill guesses their sign from the
    // nearest band voxels in scan order, which is wrong behind a hole. Ask the winding number.
    FloatTree::ValueOffIter it = grid.tree().beginValueOff();
    it.setMaxDepth(FloatTree::ValueOffIter::LEAF_DEPTH - 1); // tiles, not leaf voxels
    for (; it; ++it) {
        const CoordBBox b = it.getBoundingBox();
        const Vec3d c = xf.indexToWorld(0.5 * (b.min().asVec3d() + b.max().asVec3d()));
        it.setValue(fwn.isInside(Vec3f(float(c.x()), float(c.y()), float(c.z()))) ? -inBg : exBg);
    }
    tools::changeAsymmetricLevelSetBackground(grid.tree(), exBg, -inBg);
    tools::pruneLevelSet(grid.tree());
}

std::string settingsJson(const BakeSettings& s, double h, SignMethod used)
{
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"voxel_size\": %.9g, \"resolution\": %d, \"exterior_band_voxels\": %g, "
                  "\"interior_band_voxels\": %g, \"sign\": \"%s\", \"sign_used\": \"%s\", \"winding_beta\": %g, "
                  "\"max_active_voxels\": %llu}",
                  h, s.voxelSize > 0 ? 0 : s.resolution, double(s.exteriorBandVoxels), double(s.interiorBandVoxels),
                  toString(s.sign), toString(used), double(s.windingBeta), (unsigned long long)s.maxActiveVoxels);
    return buf;
}

} // namespace

const char* toString(SignMethod m)
{
    switch (m) {
    case SignMethod::Auto: return "auto";
    case SignMethod::FloodFill: return "flood";
    case SignMethod::WindingNumber: return "winding";
    }
    return "?";
}

SignMethod signMethodFromString(const std::string& s)
{
    if (s == "auto") return SignMethod::Auto;
    if (s == "flood") return SignMethod::FloodFill;
    if (s == "winding") return SignMethod::WindingNumber;
    throw ValueError("sign method: '" + s + "' is not one of auto, flood, winding");
}

double resolveVoxelSize(const TriMesh& mesh, const BakeSettings& s)
{
    if (!std::isfinite(s.voxelSize) || s.voxelSize < 0.0) {
        throw ValueError("voxel size: must be a finite number > 0, got " + std::to_string(s.voxelSize));
    }
    const Vec3f ext = mesh.bounds().extent();
    const double longest = std::fmax(ext.x, std::fmax(ext.y, ext.z));
    if (!(longest > 0.0) || !std::isfinite(longest)) {
        throw ValueError("mesh has a zero or non-finite bounding box: nothing to bake");
    }
    if (s.voxelSize > 0.0) return s.voxelSize;
    if (s.resolution < 4 || s.resolution > 65536) {
        throw ValueError("resolution: must be in [4, 65536] voxels along the longest axis, got " +
                         std::to_string(s.resolution));
    }
    return longest / s.resolution;
}

BakeResult bakeMesh(const TriMesh& mesh, const BakeSettings& s, const std::string& sourceName)
{
    using namespace openvdb;
    initializeOpenVdb();
    const auto t0 = Clock::now();
    BakeInterrupter interrupter(s.progress);
    interrupter.stage("validate", 0.f, 0.02f);

    BakeResult result;
    const std::string source = sourceName.empty() ? std::string("mesh") : sourceName;
    result.meshReport = validateMesh(mesh);
    throwIfInvalid(result.meshReport, source);
    requireBand(s.exteriorBandVoxels, "exterior band");
    requireBand(s.interiorBandVoxels, "interior band");
    if (!(s.windingBeta > 0.f) || !std::isfinite(s.windingBeta)) throw ValueError("winding beta: must be > 0");

    const double h = resolveVoxelSize(mesh, s);
    result.voxelSize = h;

    // Budget: the band holds about area / h^2 voxels per layer; refuse before allocating.
    const BBox3f bounds = mesh.bounds();
    const Vec3f ext = bounds.extent();
    const double longestVoxels = std::fmax(ext.x, std::fmax(ext.y, ext.z)) / h;
    // Index coordinates must stay well inside int32 (OpenVDB's Coord), wherever the mesh sits.
    const double farthest = std::fmax(std::fmax(std::fabs(bounds.min.x), std::fabs(bounds.max.x)),
                                      std::fmax(std::fmax(std::fabs(bounds.min.y), std::fabs(bounds.max.y)),
                                                std::fmax(std::fabs(bounds.min.z), std::fabs(bounds.max.z))));
    if (farthest / h + double(std::fmax(s.exteriorBandVoxels, s.interiorBandVoxels)) > double(1 << 30)) {
        throw ValueError("voxel size " + std::to_string(h) + ": the mesh lies " + std::to_string(farthest) +
                         " from the origin, beyond OpenVDB's index range at this voxel size");
    }
    // The winding path first builds an unsigned band of the wider width on both sides.
    const bool windingPath = s.sign == SignMethod::WindingNumber ||
                             (s.sign == SignMethod::Auto && !result.meshReport.isWatertight());
    const double bandVoxels = windingPath ? 2.0 * std::fmax(s.exteriorBandVoxels, s.interiorBandVoxels)
                                          : double(s.exteriorBandVoxels + s.interiorBandVoxels);
    const double estimate = surfaceArea(mesh) / (h * h) * bandVoxels;
    result.stats.estimatedActiveVoxels = std::uint64_t(std::fmin(estimate, 1.8e19));
    if (longestVoxels > double(1 << 28)) {
        throw ValueError("voxel size " + std::to_string(h) + " gives " + std::to_string(longestVoxels) +
                         " voxels along the longest axis: beyond OpenVDB's coordinate range");
    }
    if (estimate > double(s.maxActiveVoxels)) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "voxel size %g would make about %.3g active voxels (%.1f GB), over the budget of %llu; "
                      "use a larger voxel size or a lower resolution, or raise the budget (sdfbake --max-voxels, "
                      "BakeSettings::maxActiveVoxels)",
                      h, estimate, estimate * 6.0 / 1e9, (unsigned long long)s.maxActiveVoxels);
        throw ValueError(buf);
    }

    if (s.sign == SignMethod::Auto) {
        const bool closed = result.meshReport.isWatertight();
        result.signUsed = closed ? SignMethod::FloodFill : SignMethod::WindingNumber;
        result.signReason = closed ? "auto: mesh is watertight" : "auto: mesh is not watertight";
    } else {
        result.signUsed = s.sign;
        result.signReason = "forced";
    }

    std::vector<Vec3s> points(mesh.positions.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        points[i] = Vec3s(mesh.positions[i].x, mesh.positions[i].y, mesh.positions[i].z);
    }
    std::vector<Vec3I> tris(mesh.triangles.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
        tris[i] = Vec3I(mesh.triangles[i][0], mesh.triangles[i][1], mesh.triangles[i][2]);
    }
    const std::vector<Vec4I> quads;
    const math::Transform::Ptr xf = math::Transform::createLinearTransform(h);

    FloatGrid::Ptr grid;
    const bool winding = result.signUsed == SignMethod::WindingNumber;
    interrupter.stage("distance", 0.02f, winding ? 0.38f : 0.96f);
    const auto td = Clock::now();
    if (!winding) {
        grid = tools::meshToSignedDistanceField<FloatGrid>(interrupter.interrupter(), *xf, points, tris, quads,
                                                          s.exteriorBandVoxels, s.interiorBandVoxels);
    } else {
        grid = tools::meshToUnsignedDistanceField<FloatGrid>(interrupter.interrupter(), *xf, points, tris, quads,
                                                            std::fmax(s.exteriorBandVoxels, s.interiorBandVoxels));
    }
    interrupter.throwIfStopped();
    result.stats.distanceSeconds = secondsSince(td);

    if (winding) {
        interrupter.stage("sign", 0.40f, 0.58f);
        const auto ts = Clock::now();
        signWithWindingNumbers(*grid, mesh, s, h, interrupter);
        result.stats.signSeconds = secondsSince(ts);
    }
    interrupter.stage("finish", 0.98f, 0.02f);
    // A mesh that encloses no volume (one flat sheet, a surface the winding number finds no
    // inside of) bakes to a field with nothing below 0: a collider every cloth passes through.
    // Refused here, where the mesh is named, rather than at a scene's load.
    if (grid->activeVoxelCount() > 0) {
        const float least = leastActiveValue(*grid);
        if (!(least < 0.f)) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "the baked field has no value below 0 (least %g voxels)", double(least / h));
            throw ValueError((sourceName.empty() ? std::string("mesh") : sourceName) +
                             ": encloses no volume: " + buf +
                             ", so a cloth would pass through it; a flat or open sheet needs a thickness (solidify "
                             "it) or closing");
        }
    }

    grid->setName("surface");
    grid->setGridClass(GRID_LEVEL_SET);
    grid->setCreator(std::string("sdfcloth ") + SDFCLOTH_VERSION_STRING);
    grid->insertMeta("sdfcloth:version", StringMetadata(SDFCLOTH_VERSION_STRING));
    grid->insertMeta("sdfcloth:voxel_size", DoubleMetadata(h));
    grid->insertMeta("sdfcloth:exterior_band_voxels", FloatMetadata(s.exteriorBandVoxels));
    grid->insertMeta("sdfcloth:interior_band_voxels", FloatMetadata(s.interiorBandVoxels));
    grid->insertMeta("sdfcloth:sign_method", StringMetadata(toString(result.signUsed)));
    grid->insertMeta("sdfcloth:sign_reason", StringMetadata(result.signReason));
    grid->insertMeta("sdfcloth:bake_settings", StringMetadata(settingsJson(s, h, result.signUsed)));
    grid->insertMeta("sdfcloth:source_triangles", Int64Metadata(Int64(mesh.triangleCount())));
    grid->insertMeta("sdfcloth:source_watertight", BoolMetadata(result.meshReport.isWatertight()));
    if (!sourceName.empty()) grid->insertMeta("sdfcloth:source_file", StringMetadata(sourceName));

    result.stats.activeVoxels = grid->activeVoxelCount();
    result.stats.leafNodes = grid->tree().leafCount();
    result.stats.memoryBytes = grid->memUsage();
    result.grid = grid;
    result.stats.totalSeconds = secondsSince(t0);
    interrupter.report(1.f, true);
    return result;
}

BakeResult bakeMeshFile(const std::string& path, const BakeSettings& settings)
{
    const std::string hash = fileContentHash(path); // of the bytes that are then loaded
    const TriMesh mesh = loadMesh(path);
    BakeResult r = bakeMesh(mesh, settings, path);
    stampSourceFile(*r.grid, path, hash);
    return r;
}

void stampSourceFile(openvdb::GridBase& grid, const std::string& path, const std::string& contentHash)
{
    grid.insertMeta("sdfcloth:source_file", openvdb::StringMetadata(path));
    grid.insertMeta("sdfcloth:source_hash", openvdb::StringMetadata(contentHash));
}

openvdb::FloatGrid::Ptr sampleSdfLevelSet(const Sdf& sdf, const BBox3f& region, double voxel, double exteriorBandM,
                                          double interiorBandM)
{
    if (!(voxel > 0.0) || !std::isfinite(voxel)) throw ValueError("sampleSdfLevelSet: voxel size must be > 0");
    if (!(exteriorBandM > 0.0) || !(interiorBandM > 0.0)) throw ValueError("sampleSdfLevelSet: bands must be > 0");
    for (int a = 0; a < 3; ++a) {
        if (!(region.min[a] <= region.max[a]) || !std::isfinite(region.min[a]) || !std::isfinite(region.max[a]))
            throw ValueError("sampleSdfLevelSet: the region must be a non-empty, finite box");
    }
    initializeOpenVdb();
    const float bg = float(exteriorBandM), inner = float(interiorBandM);
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(bg);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    grid->setName("surface");
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = int(std::floor((region.min[a] - exteriorBandM) / voxel)) - 1;
        hi[a] = int(std::ceil((region.max[a] + exteriorBandM) / voxel)) + 1;
    }
    constexpr int B = 8;
    const double halfDiagonal = voxel * B * 0.8661; // of a block
    auto acc = grid->getAccessor();
    for (int bi = lo[0]; bi <= hi[0]; bi += B)
        for (int bj = lo[1]; bj <= hi[1]; bj += B)
            for (int bk = lo[2]; bk <= hi[2]; bk += B) {
                const Vec3f c{float((bi + 0.5 * (B - 1)) * voxel), float((bj + 0.5 * (B - 1)) * voxel),
                              float((bk + 0.5 * (B - 1)) * voxel)};
                const float phiC = sdf.wsValue(c);
                if (phiC > exteriorBandM + halfDiagonal || phiC < -(interiorBandM + halfDiagonal)) continue;
                for (int i = bi; i < bi + B && i <= hi[0]; ++i)
                    for (int j = bj; j < bj + B && j <= hi[1]; ++j)
                        for (int k = bk; k < bk + B && k <= hi[2]; ++k) {
                            const float phi =
                                sdf.wsValue(Vec3f{float(i * voxel), float(j * voxel), float(k * voxel)});
                            if (phi < bg && phi > -inner) acc.setValue(openvdb::Coord(i, j, k), phi);
                        }
            }
    openvdb::tools::signedFloodFillWithValues(grid->tree(), bg, -inner);
    return grid;
}

} // namespace sdfcloth
