// bench_far_field: what VdbSdf's far field costs, and when (a scene pays only for the
// effects it asks for). The grid: data/scenes/box.vdb (sdfbake of data/meshes/box.obj), or an
// analytic sphere level set in smoke mode (SDFCLOTH_BENCH_SMOKE=1).
//   Load/off     readVdb + VdbSdf construction, far field off
//   Load/lazy    the same with the far field on (the default): only its scan runs on load
//   Load/eager   lazy + prepareFarField(): what every load paid before the build was lazy
//   FirstDeepQuery  one wsValueAndGradient at the solid's centre on a fresh lazy VdbSdf: the
//                   build it triggers plus the query (construction not timed)
//   DeepQuery       the same query once built (the steady-state cost)
// Counters: query_MB (VdbSdf::queryMemoryBytes after the run), build_ms (farField().buildMs).
#include "common.h"

#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/vdb_sdf.h>

#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <string>

namespace {

using namespace sdfcloth;

enum class Mode { Off, Lazy, Eager };

std::string boxVdb() { return std::string(SDFCLOTH_SOURCE_DIR) + "/data/scenes/box.vdb"; }

/// The grid as a load reads it (from the file, or the smoke sphere).
openvdb::FloatGrid::Ptr loadGrid()
{
    if (bench::smokeMode()) return openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.f, {0, 0, 0}, 0.05f, 3.f);
    for (const auto& g : readVdb(boxVdb()))
        if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) return f;
    return nullptr;
}

bool haveInput(benchmark::State& state)
{
    initializeOpenVdb();
    if (bench::smokeMode() || std::filesystem::exists(boxVdb())) return true;
    state.SkipWithError("data/scenes/box.vdb not found (sdfbake data/meshes/box.obj -o data/scenes/box.vdb)");
    return false;
}

Vec3f centre(const VdbSdf& sdf)
{
    const BBox3f b = sdf.wsBounds();
    return (b.min + b.max) * 0.5f;
}

void Load(benchmark::State& state, Mode mode)
{
    if (!haveInput(state)) return;
    std::size_t bytes = 0;
    double buildMs = 0.0;
    for (auto _ : state) {
        VdbSdfSettings s;
        s.farField = mode != Mode::Off;
        VdbSdf sdf(loadGrid(), s);
        if (mode == Mode::Eager) sdf.prepareFarField();
        benchmark::DoNotOptimize(sdf.wsValue(sdf.wsBounds().max)); // a query outside: builds nothing
        bytes = sdf.queryMemoryBytes();
        buildMs = sdf.farField().buildMs;
    }
    state.counters["query_MB"] = double(bytes) / 1e6;
    state.counters["build_ms"] = buildMs;
}

void FirstDeepQuery(benchmark::State& state)
{
    if (!haveInput(state)) return;
    const openvdb::FloatGrid::Ptr grid = loadGrid();
    double buildMs = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        auto sdf = std::make_unique<VdbSdf>(grid);
        const Vec3f c = centre(*sdf);
        state.ResumeTiming();
        Vec3f g;
        benchmark::DoNotOptimize(sdf->wsValueAndGradient(c, &g));
        state.PauseTiming();
        if (!sdf->farFieldBuilt()) state.SkipWithError("the deep query did not build the far field");
        buildMs = sdf->farField().buildMs;
        sdf.reset();
        state.ResumeTiming();
    }
    state.counters["build_ms"] = buildMs;
}

void DeepQuery(benchmark::State& state)
{
    if (!haveInput(state)) return;
    const VdbSdf sdf(loadGrid());
    sdf.prepareFarField();
    const Vec3f c = centre(sdf);
    for (auto _ : state) {
        Vec3f g;
        benchmark::DoNotOptimize(sdf.wsValueAndGradient(c, &g));
    }
}

BENCHMARK_CAPTURE(Load, off, Mode::Off)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(Load, lazy, Mode::Lazy)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(Load, eager, Mode::Eager)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(FirstDeepQuery)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(DeepQuery)->Unit(benchmark::kNanosecond);

} // namespace

BENCHMARK_MAIN();
