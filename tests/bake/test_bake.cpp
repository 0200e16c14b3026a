// Bake accuracy against exact distances, settings validation, metadata, determinism.
#include "util/test_paths.h"

#include <sdfcloth/bake/accuracy.h>
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/mesh/distance.h>
#include <sdfcloth/mesh/winding_number.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {

std::string dataMesh(const std::string& name) { return test::sourceDir() + "/data/meshes/" + name; }

/// Random points in the band of `grid` whose exact distance is at least one voxel inside the
/// band, with their exact signed distance (MeshDistance magnitude, exact winding-number sign).
struct BandSample {
    Vec3f p;
    float exact;
};
std::vector<BandSample> bandSamples(const TriMesh& mesh, const openvdb::FloatGrid& grid, double h, float bandVoxels,
                                    std::size_t n, unsigned seed)
{
    std::vector<openvdb::Coord> active;
    for (auto it = grid.cbeginValueOn(); it; ++it) active.push_back(it.getCoord());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    const MeshDistance dist(mesh);
    std::vector<BandSample> out;
    while (out.size() < n) {
        const openvdb::Coord c = active[rng() % active.size()];
        // One draw per statement: the order of a call's arguments is unspecified, and GCC and
        // clang would draw different points.
        const double ox = u(rng), oy = u(rng), oz = u(rng);
        const openvdb::Vec3d w = grid.transform().indexToWorld(openvdb::Vec3d(c.x() + ox, c.y() + oy, c.z() + oz));
        const Vec3f p(float(w.x()), float(w.y()), float(w.z()));
        const float d = dist.closest(p).distance;
        if (d > (bandVoxels - 1.f) * h) continue;
        const bool inside = exactWindingNumber(mesh, p) > 0.5;
        out.push_back({p, inside ? -d : d});
    }
    return out;
}

void expectMatchesExactSdf(const std::string& name, SignMethod sign)
{
    const TriMesh mesh = loadMesh(dataMesh(name));
    BakeSettings s;
    s.resolution = 128;
    s.sign = sign;
    const BakeResult r = bakeMesh(mesh, s);
    const double h = r.voxelSize;
    const VdbSdf sdf(r.grid);

    double sumSq = 0.0, maxErr = 0.0;
    const auto samples = bandSamples(mesh, *r.grid, h, 3.f, 4000, 11);
    for (const auto& b : samples) {
        const double e = std::fabs(double(sdf.wsValue(b.p)) - double(b.exact)) / h;
        sumSq += e * e;
        maxErr = std::max(maxErr, e);
    }
    const double rms = std::sqrt(sumSq / double(samples.size()));
    std::cout << name << " (" << toString(r.signUsed) << "): band error RMS " << rms << " max " << maxErr << " voxels\n";
    EXPECT_LT(rms, 0.1) << name;

    // |grad phi| of the grid: central differences at every band voxel whose +-1 neighbours
    // are all inside the band (|phi| <= (band - 1) voxels, OpenVDB's own norm-grad check), and
    // the gradient our trilinear interpolant returns at the centre of every cell whose eight
    // corners all lie within two voxels of the surface.
    auto acc = r.grid->getConstAccessor();
    std::size_t goodCd = 0, totalCd = 0, goodCell = 0, totalCell = 0;
    for (auto it = r.grid->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        if (std::fabs(*it) <= 2.0 * h) {
            const auto diff = [&](int axis) {
                openvdb::Coord a = c, b = c;
                a[axis] += 1;
                b[axis] -= 1;
                return (acc.getValue(a) - acc.getValue(b)) / (2.0 * h);
            };
            const double l = std::sqrt(diff(0) * diff(0) + diff(1) * diff(1) + diff(2) * diff(2));
            goodCd += l >= 0.97 && l <= 1.03;
            ++totalCd;
        }
        bool near = true;
        for (int n = 0; n < 8 && near; ++n) {
            near = std::fabs(acc.getValue(c.offsetBy(n >> 2, (n >> 1) & 1, n & 1))) <= 2.0 * h;
        }
        if (!near) continue;
        const openvdb::Vec3d w = r.grid->transform().indexToWorld(c.asVec3d() + openvdb::Vec3d(0.5));
        Vec3f g;
        sdf.wsValueAndGradient(Vec3f(float(w.x()), float(w.y()), float(w.z())), &g);
        const float l = length(g);
        goodCell += l >= 0.97f && l <= 1.03f;
        ++totalCell;
    }
    const double fracCd = double(goodCd) / double(totalCd), fracCell = double(goodCell) / double(totalCell);
    std::cout << name << ": |grad| in [0.97, 1.03] on " << 100.0 * fracCd << "% of " << totalCd
              << " band voxels (central differences), " << 100.0 * fracCell << "% of " << totalCell
              << " cells (interpolant)\n";
    EXPECT_GE(fracCd, 0.95) << name;
    EXPECT_GE(fracCell, 0.95) << name;
}

} // namespace

TEST(Bake, UvSphereMatchesExactSdf) { expectMatchesExactSdf("uv-sphere.obj", SignMethod::Auto); }
TEST(Bake, BoxMatchesExactSdf) { expectMatchesExactSdf("box.obj", SignMethod::Auto); }
TEST(Bake, WindingSignOnClosedMeshMatchesExactSdfToo) { expectMatchesExactSdf("uv-sphere.obj", SignMethod::WindingNumber); }

TEST(Bake, BoxMatchesTheAnalyticBoxSdf)
{
    // data/meshes/box.obj is exactly the box of half-extents (0.4, 0.3, 0.2): its grid must
    // match BoxSdf (no mesh code involved in the reference) at random band points.
    const TriMesh mesh = loadMesh(dataMesh("box.obj"));
    BakeSettings s;
    s.resolution = 128;
    const BakeResult r = bakeMesh(mesh, s);
    const double h = r.voxelSize;
    const VdbSdf sdf(r.grid);
    const BoxSdf exact({0, 0, 0}, {0.4f, 0.3f, 0.2f});
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> ux(-0.45f, 0.45f), uy(-0.35f, 0.35f), uz(-0.25f, 0.25f);
    double sumSq = 0.0;
    std::size_t n = 0;
    while (n < 20000) {
        const Vec3f p{ux(rng), uy(rng), uz(rng)};
        const float e = exact.wsValue(p);
        if (std::fabs(e) > 2.0 * h) continue;
        const double err = (double(sdf.wsValue(p)) - e) / h;
        sumSq += err * err;
        ++n;
    }
    const double rms = std::sqrt(sumSq / double(n));
    std::cout << "box vs BoxSdf: RMS " << rms << " voxels\n";
    EXPECT_LT(rms, 0.1);
}

TEST(Bake, FloodAndWindingAgreeOnAClosedMesh)
{
    const TriMesh mesh = loadMesh(dataMesh("box.obj"));
    BakeSettings s;
    s.resolution = 96;
    s.sign = SignMethod::FloodFill;
    const BakeResult flood = bakeMesh(mesh, s);
    s.sign = SignMethod::WindingNumber;
    const BakeResult wind = bakeMesh(mesh, s);
    EXPECT_EQ(flood.signUsed, SignMethod::FloodFill);
    EXPECT_EQ(wind.signUsed, SignMethod::WindingNumber);
    const VdbSdf a(flood.grid), b(wind.grid);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    std::size_t differ = 0;
    for (int n = 0; n < 20000; ++n) {
        const Vec3f p{u(rng), u(rng), u(rng)};
        differ += std::fabs(a.wsValue(p) - b.wsValue(p)) > 0.01 * flood.voxelSize;
    }
    EXPECT_LT(differ, 20u); // both exact; a few cells at voxel-thin sign transitions may differ
}

TEST(Bake, AutoPicksBySealedness)
{
    TriMesh mesh = loadMesh(dataMesh("box.obj"));
    BakeSettings s;
    s.resolution = 32;
    EXPECT_EQ(bakeMesh(mesh, s).signUsed, SignMethod::FloodFill);
    mesh.triangles.pop_back(); // a hole
    const BakeResult r = bakeMesh(mesh, s);
    EXPECT_EQ(r.signUsed, SignMethod::WindingNumber);
    EXPECT_EQ(r.signReason, "auto: mesh is not watertight");
}

TEST(Bake, AsymmetricBandsSetBackgroundAndInteriorTiles)
{
    const TriMesh mesh = loadMesh(dataMesh("uv-sphere.obj"));
    for (const SignMethod sign : {SignMethod::FloodFill, SignMethod::WindingNumber}) {
        BakeSettings s;
        s.resolution = 64;
        s.exteriorBandVoxels = 2.f;
        s.interiorBandVoxels = 5.f;
        s.sign = sign;
        const BakeResult r = bakeMesh(mesh, s);
        const float h = float(r.voxelSize);
        EXPECT_FLOAT_EQ(r.grid->background(), 2.f * h);
        float lo = INFINITY, hi = -INFINITY;
        for (auto it = r.grid->cbeginValueOn(); it; ++it) lo = std::min(lo, *it), hi = std::max(hi, *it);
        EXPECT_GE(lo, -5.f * h * 1.0001f);
        EXPECT_LT(lo, -4.f * h);
        EXPECT_LE(hi, 2.f * h * 1.0001f);
        // The far field would answer deep inside with the distance it rebuilds: off, the query
        // reads the interior tile itself.
        VdbSdfSettings raw;
        raw.farField = false;
        const VdbSdf sdf(r.grid, raw);
        EXPECT_FLOAT_EQ(sdf.wsValue({0, 0, 0}), -5.f * h); // the interior tile value
        EXPECT_FLOAT_EQ(sdf.wsValue({3, 0, 0}), 2.f * h);
        // Just outside the 2-voxel exterior band but inside the 5-voxel width the unsigned
        // pass computed, the space must read "outside": no leaf voxel there may keep a sign
        // guessed by flood fill from the interior side of the same leaf.
        std::mt19937 rng(8);
        std::normal_distribution<float> g;
        std::size_t wrong = 0;
        for (int n = 0; n < 5000; ++n) {
            const Vec3f d = normalizedOrZero(Vec3f{g(rng), g(rng), g(rng)});
            wrong += sdf.wsValue(d * (0.5f + 3.5f * h)) <= 0.f;   // 3.5 voxels outside
            wrong += sdf.wsValue(d * (0.5f - 6.5f * h)) >= 0.f;   // 6.5 voxels inside
        }
        EXPECT_EQ(wrong, 0u) << toString(sign);
    }
}

TEST(Bake, RefusesBadSettingsUpFront)
{
    const TriMesh mesh = loadMesh(dataMesh("uv-sphere.obj"));
    const auto expectValueError = [&](BakeSettings s, const std::string& needle) {
        try {
            bakeMesh(mesh, s);
            ADD_FAILURE() << "expected ValueError containing '" << needle << "'";
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    BakeSettings s;
    s.voxelSize = -1.0;
    expectValueError(s, "voxel size");
    s.voxelSize = NAN;
    expectValueError(s, "voxel size");
    s.voxelSize = INFINITY;
    expectValueError(s, "voxel size");
    s = {};
    s.resolution = 0;
    expectValueError(s, "resolution");
    s = {};
    s.exteriorBandVoxels = 0.5f;
    expectValueError(s, "exterior band");
    s = {};
    s.interiorBandVoxels = NAN;
    expectValueError(s, "interior band");
    s = {};
    s.voxelSize = 1e-6; // ~1e12 voxels: refused before anything is allocated
    expectValueError(s, "budget");
    s = {};
    s.maxActiveVoxels = 1000;
    expectValueError(s, "raise the budget (sdfbake --max-voxels, BakeSettings::maxActiveVoxels)");

    TriMesh flat;
    flat.positions = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
    flat.triangles = {{0, 1, 2}};
    EXPECT_THROW(bakeMesh(flat, BakeSettings{}), ValueError);

    // A flat sheet (two triangles, no thickness) encloses no volume: refused with the mesh's
    // name, not baked into a field a cloth would pass through.
    TriMesh sheet;
    sheet.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
    sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
    BakeSettings coarse;
    coarse.resolution = 32;
    try {
        bakeMesh(sheet, coarse, "sheet.obj");
        ADD_FAILURE() << "baked a flat sheet";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("sheet.obj: encloses no volume: the baked field has no value below 0"),
                  std::string::npos)
            << e.what();
    }
    TriMesh nan = mesh;
    nan.positions[3].y = NAN;
    EXPECT_THROW(bakeMesh(nan, BakeSettings{}), FormatError);
    EXPECT_THROW(signMethodFromString("sometimes"), ValueError);
}

TEST(Bake, ProgressReportsStagesInOrderAndCanInterrupt)
{
    const TriMesh mesh = loadMesh(dataMesh("uv-sphere.obj"));
    for (const SignMethod sign : {SignMethod::FloodFill, SignMethod::WindingNumber}) {
        BakeSettings s;
        s.resolution = 64;
        s.sign = sign;
        std::vector<std::string> stages;
        float last = -1.f;
        bool monotonic = true;
        s.progress = [&](std::string_view stage, float f) {
            if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
            monotonic = monotonic && f >= last && f <= 1.f;
            last = f;
            return true;
        };
        bakeMesh(mesh, s);
        EXPECT_TRUE(monotonic);
        EXPECT_FLOAT_EQ(last, 1.f);
        std::vector<std::string> expected{"validate", "distance"};
        if (sign == SignMethod::WindingNumber) expected.push_back("sign");
        expected.push_back("finish");
        EXPECT_EQ(stages, expected);

        int calls = 0;
        s.progress = [&](std::string_view stage, float) { return ++calls < 2 || stage == "validate"; };
        EXPECT_THROW(bakeMesh(mesh, s), InterruptedError);
    }
}

TEST(Bake, MetadataAndRoundTripThroughPlainOpenVdb)
{
    const std::string src = dataMesh("box.obj");
    BakeSettings s;
    s.resolution = 48;
    const BakeResult r = bakeMeshFile(src, s);
    const std::string out = test::scratchDir("bake_roundtrip") + "/box.vdb";
    writeVdb(out, openvdb::GridCPtrVec{r.grid});

    openvdb::io::File file(out);
    file.open();
    const openvdb::GridBase::Ptr base = file.readGrid("surface");
    file.close();
    const auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_EQ(g->activeVoxelCount(), r.grid->activeVoxelCount());
    EXPECT_DOUBLE_EQ(g->voxelSize()[0], r.voxelSize);
    auto acc = r.grid->getConstAccessor();
    for (auto it = g->cbeginValueOn(); it; ++it) ASSERT_EQ(*it, acc.getValue(it.getCoord()));
    for (const char* key : {"sdfcloth:voxel_size", "sdfcloth:exterior_band_voxels", "sdfcloth:interior_band_voxels",
                            "sdfcloth:sign_method", "sdfcloth:bake_settings", "sdfcloth:source_file",
                            "sdfcloth:source_hash", "sdfcloth:version"}) {
        EXPECT_TRUE((*g)[key]) << key;
    }
    EXPECT_EQ(g->metaValue<std::string>("sdfcloth:source_file"), src);
    EXPECT_EQ(g->metaValue<std::string>("sdfcloth:sign_method"), "flood");
    EXPECT_EQ(g->metaValue<std::string>("sdfcloth:source_hash").rfind("xxh3-128:", 0), 0u);
}

TEST(Bake, BitwiseDeterministicAcrossThreadCounts)
{
    TriMesh mesh = loadMesh(dataMesh("uv-sphere.obj"));
    mesh.triangles.resize(mesh.triangles.size() - 7); // open: exercise the winding path too
    for (const SignMethod sign : {SignMethod::FloodFill, SignMethod::WindingNumber}) {
        BakeSettings s;
        s.resolution = 80;
        s.sign = sign;
        BakeResult one;
        {
            tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
            one = bakeMesh(mesh, s);
        }
        const BakeResult many = bakeMesh(mesh, s);
        ASSERT_EQ(one.grid->activeVoxelCount(), many.grid->activeVoxelCount());
        auto acc = many.grid->getConstAccessor();
        for (auto it = one.grid->cbeginValueAll(); it; ++it) {
            ASSERT_EQ(*it, acc.getValue(it.getCoord())) << toString(sign);
            ASSERT_EQ(it.isValueOn(), acc.isValueOn(it.getCoord()));
        }
    }
}

TEST(BakeAccuracy, ReportsSubVoxelErrorsOnAClosedMesh)
{
    const TriMesh mesh = loadMesh(dataMesh("uv-sphere.obj"));
    BakeSettings s;
    s.resolution = 64;
    const BakeResult r = bakeMesh(mesh, s);
    BakeAccuracySettings as;
    as.surfaceSamples = as.bandSamples = 3000;
    const BakeAccuracy a = measureBakeAccuracy(mesh, r.grid, as);
    EXPECT_EQ(a.surfaceSamples, 3000u);
    EXPECT_EQ(a.bandSamples, 3000u);
    EXPECT_LT(a.surfaceRmsVoxels, 0.05);
    EXPECT_LT(a.surfaceMaxVoxels, 0.3);
    EXPECT_LT(a.bandRmsVoxels, 0.05);
    EXPECT_EQ(a.bandSignErrors, 0u);
    const BakeAccuracy again = measureBakeAccuracy(mesh, r.grid, as);
    EXPECT_EQ(again.bandRmsVoxels, a.bandRmsVoxels); // same seed, same numbers

    // A grid shifted by half a voxel is detected as half a voxel off.
    auto shifted = r.grid->deepCopy();
    auto xf = shifted->transform().copy();
    xf->postTranslate(openvdb::Vec3d(0.5 * r.voxelSize, 0, 0));
    shifted->setTransform(xf);
    const BakeAccuracy bad = measureBakeAccuracy(mesh, shifted, as);
    EXPECT_GT(bad.surfaceRmsVoxels, 0.2);
}
