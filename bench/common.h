// Shared helpers of the benchmark programs: inputs (meshes, cached baked grids, query points),
// the smoke switch, and a console reporter that ends with a side-by-side summary table.
#pragma once

#include <sdfcloth/mesh/tri_mesh.h>
#include <sdfcloth/util/vec.h>

#include <benchmark/benchmark.h>
#include <openvdb/openvdb.h>

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sdfcloth::bench {

/// SDFCLOTH_BENCH_SMOKE set to anything but "" or "0": tiny analytic inputs, no shared meshes.
bool smokeMode();

/// ../shared/data/meshes/<name> (absolute), or "" when the file is missing.
std::string sharedMesh(const std::string& name);
/// <build>/bench-cache, created on demand.
std::string cacheDir();

/// A closed, watertight icosphere (radius r, `subdivisions` Loop-style midpoint splits of an
/// icosahedron: 20 * 4^s triangles).
TriMesh makeIcosphere(int subdivisions, float radius = 1.f);

/// The grid bakeMesh(mesh at `meshPath`, resolution, sign = flood/winding/auto) makes, read from
/// cacheDir() when a file baked from the same mesh content and settings is there, else baked
/// and written there. `log` lines go to stderr.
openvdb::FloatGrid::Ptr cachedBake(const std::string& meshPath, int resolution, const std::string& sign);

/// `n` points near the surface: area-weighted random points on the triangles, pushed along the
/// triangle normal by a uniform offset in [-offset, offset]. Deterministic for a seed.
std::vector<Vec3f> nearSurfacePoints(const TriMesh& mesh, std::size_t n, float offset, std::uint64_t seed);
/// Sorted along a Morton (Z-order) curve of their position: what spatially coherent cloth
/// vertices look like to the sampler.
void mortonSort(std::vector<Vec3f>& points);
/// Random order.
void shuffle(std::vector<Vec3f>& points, std::uint64_t seed);

/// A ConsoleReporter that remembers every (non-aggregate) run, and after the last benchmark
/// prints the summary the `summarize` callback builds from them. With --benchmark_repetitions
/// the console shows only the aggregates; do not pass --benchmark_display_aggregates_only (it
/// would hide the repetitions from this reporter, and the summary would be empty).
class SummaryReporter : public benchmark::ConsoleReporter {
public:
    struct Result {
        std::vector<double> realSeconds; ///< per iteration, one entry per repetition
        std::vector<double> itemsPerSecond;
        std::map<std::string, double> counters; ///< of the last repetition
        bool error = false;
        std::string errorMessage;
        /// Best over repetitions (most items/s, fewest seconds): on a shared machine other
        /// processes only ever slow a run down, so the best of interleaved repetitions is the
        /// most repeatable estimate. The JSON output has every repetition and the medians.
        double bestItemsPerSecond() const;
        double bestSeconds() const;
    };
    using Summarize = std::function<void(const std::map<std::string, Result>& byName, std::ostream& out)>;

    /// Call with main's argc/argv before benchmark::Initialize: colour and tabular output the
    /// way the --benchmark_color / --benchmark_counters_tabular flags ask (benchmark applies them
    /// only to its own default reporter).
    static OutputOptions optionsFromArgs(int argc, char** argv);
    SummaryReporter(Summarize summarize, OutputOptions options);
    void ReportRuns(const std::vector<Run>& runs) override;
    void Finalize() override;
    /// Whether a benchmark reported an error (SkipWithError): main() then exits with 1, so the
    /// ctest smoke runs fail on a failed correctness guard.
    bool anyError() const;

private:
    Summarize mSummarize;
    std::map<std::string, Result> mResults;
};

/// Prints machine context useful next to numbers: hardware threads, load average.
std::string machineLine();

} // namespace sdfcloth::bench
