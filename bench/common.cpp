#include "common.h"

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/util/hash.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>
#include <unordered_map>

#include <unistd.h>

namespace sdfcloth::bench {

bool smokeMode()
{
    const char* v = std::getenv("SDFCLOTH_BENCH_SMOKE");
    return v && *v && std::string(v) != "0";
}

std::string sharedMesh(const std::string& name)
{
    const std::filesystem::path p = std::filesystem::path(SDFCLOTH_SHARED_MESHES) / name;
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec) ? p.string() : std::string();
}

std::string cacheDir()
{
    const char* env = std::getenv("SDFCLOTH_BENCH_CACHE");
    const std::string dir = env && *env ? env : SDFCLOTH_BENCH_CACHE;
    std::filesystem::create_directories(dir);
    return dir;
}

TriMesh makeIcosphere(int subdivisions, float radius)
{
    TriMesh m;
    const float t = (1.f + std::sqrt(5.f)) / 2.f;
    const float base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (const auto& p : base) m.positions.push_back(normalizedOrZero(Vec3f(p[0], p[1], p[2])));
    m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                   {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::unordered_map<std::uint64_t, std::uint32_t> mid;
        const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
            const auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const std::uint32_t idx = std::uint32_t(m.positions.size());
            m.positions.push_back(normalizedOrZero(m.positions[a] + m.positions[b]));
            mid.emplace(key, idx);
            return idx;
        };
        std::vector<Tri> next;
        next.reserve(m.triangles.size() * 4);
        for (const Tri& tr : m.triangles) {
            const std::uint32_t ab = midpoint(tr[0], tr[1]), bc = midpoint(tr[1], tr[2]), ca = midpoint(tr[2], tr[0]);
            next.push_back({tr[0], ab, ca});
            next.push_back({tr[1], bc, ab});
            next.push_back({tr[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        m.triangles.swap(next);
    }
    for (Vec3f& p : m.positions) p *= radius;
    return m;
}

openvdb::FloatGrid::Ptr cachedBake(const std::string& meshPath, int resolution, const std::string& sign)
{
    initializeOpenVdb();
    const std::string hash = fileContentHash(meshPath);
    const std::string stem = std::filesystem::path(meshPath).stem().string();
    const std::string file = cacheDir() + "/" + stem + "-r" + std::to_string(resolution) + "-" + sign + ".vdb";
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec)) {
        try {
            openvdb::FloatGrid::Ptr g = readFloatGrid(file);
            const auto meta = g->getMetadata<openvdb::StringMetadata>("sdfcloth:source_hash");
            if (meta && meta->value() == hash) return g;
            std::fprintf(stderr, "bench-cache: %s is stale (mesh changed), re-baking\n", file.c_str());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench-cache: cannot use %s (%s), re-baking\n", file.c_str(), e.what());
        }
    }
    BakeSettings s;
    s.resolution = resolution;
    s.sign = signMethodFromString(sign);
    const auto t0 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "bench-cache: baking %s at %d (sign %s)...\n", meshPath.c_str(), resolution, sign.c_str());
    BakeResult r = bakeMeshFile(meshPath, s); // records the mesh's content hash for the cache check
    std::fprintf(stderr, "bench-cache: baked in %.1f s, %.1f MB -> %s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                 double(r.grid->memUsage()) / 1e6, file.c_str());
    writeVdb(file, {r.grid});
    return r.grid;
}

std::vector<Vec3f> nearSurfacePoints(const TriMesh& mesh, std::size_t n, float offset, std::uint64_t seed)
{
    std::vector<double> cdf(mesh.triangles.size());
    std::vector<Vec3f> normals(mesh.triangles.size());
    double total = 0.0;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Tri& tr = mesh.triangles[t];
        const Vec3f c = cross(mesh.positions[tr[1]] - mesh.positions[tr[0]], mesh.positions[tr[2]] - mesh.positions[tr[0]]);
        total += 0.5 * double(length(c));
        cdf[t] = total;
        normals[t] = normalizedOrZero(c);
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pick(0.0, total);
    std::uniform_real_distribution<float> u01(0.f, 1.f), off(-offset, offset);
    std::vector<Vec3f> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t t = std::size_t(std::lower_bound(cdf.begin(), cdf.end(), pick(rng)) - cdf.begin());
        const Tri& tr = mesh.triangles[std::min(t, cdf.size() - 1)];
        float a = u01(rng), b = u01(rng);
        if (a + b > 1.f) a = 1.f - a, b = 1.f - b;
        const Vec3f& p0 = mesh.positions[tr[0]];
        const Vec3f p = p0 + (mesh.positions[tr[1]] - p0) * a + (mesh.positions[tr[2]] - p0) * b;
        pts[i] = p + normals[std::min(t, cdf.size() - 1)] * off(rng);
    }
    return pts;
}

namespace {
std::uint64_t spreadBits21(std::uint64_t x)
{
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
}
} // namespace

void mortonSort(std::vector<Vec3f>& points)
{
    BBox3f box;
    for (const Vec3f& p : points) box.expand(p);
    const Vec3f ext = box.extent();
    const float longest = std::max(ext.x, std::max(ext.y, ext.z));
    const float scale = longest > 0.f ? float((1 << 21) - 1) / longest : 0.f;
    std::vector<std::pair<std::uint64_t, Vec3f>> keyed(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3f q = (points[i] - box.min) * scale;
        keyed[i] = {spreadBits21(std::uint64_t(q.x)) << 2 | spreadBits21(std::uint64_t(q.y)) << 1 |
                        spreadBits21(std::uint64_t(q.z)),
                    points[i]};
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < points.size(); ++i) points[i] = keyed[i].second;
}

void shuffle(std::vector<Vec3f>& points, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::shuffle(points.begin(), points.end(), rng);
}


double SummaryReporter::Result::bestItemsPerSecond() const
{
    return itemsPerSecond.empty() ? 0.0 : *std::max_element(itemsPerSecond.begin(), itemsPerSecond.end());
}
double SummaryReporter::Result::bestSeconds() const
{
    return realSeconds.empty() ? 0.0 : *std::min_element(realSeconds.begin(), realSeconds.end());
}

SummaryReporter::OutputOptions SummaryReporter::optionsFromArgs(int argc, char** argv)
{
    std::string color = "auto";
    bool tabular = true; // our counters read best in columns; --benchmark_counters_tabular=false turns it off
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a.rfind("--benchmark_color=", 0) == 0) color = a.substr(18);
        if (a.rfind("--benchmark_counters_tabular=", 0) == 0) {
            const std::string v = a.substr(29);
            tabular = !(v == "false" || v == "no" || v == "0");
        }
    }
    bool useColor;
    if (color == "false" || color == "no" || color == "0") useColor = false;
    else if (color == "true" || color == "yes" || color == "1") useColor = true;
    else {
        const char* term = std::getenv("TERM");
        useColor = isatty(STDOUT_FILENO) && term && std::string(term) != "dumb";
    }
    return OutputOptions((useColor ? OO_Color : OO_None) | (tabular ? OO_Tabular : OO_None));
}

SummaryReporter::SummaryReporter(Summarize summarize, OutputOptions options)
    : ConsoleReporter(options), mSummarize(std::move(summarize))
{
}

void SummaryReporter::ReportRuns(const std::vector<Run>& runs)
{
    for (const Run& r : runs) {
        // function_name: the name we registered, without the "/real_time"-style suffixes.
        Result& res = mResults[r.run_name.function_name];
        if (r.run_type == Run::RT_Aggregate) continue;
        if (r.error_occurred) {
            res.error = true;
            res.errorMessage = r.error_message;
            continue;
        }
        res.realSeconds.push_back(r.real_accumulated_time / double(std::max<benchmark::IterationCount>(r.iterations, 1)));
        const auto it = r.counters.find("items_per_second");
        if (it != r.counters.end()) res.itemsPerSecond.push_back(it->second.value);
        for (const auto& [k, c] : r.counters) res.counters[k] = c.value;
    }
    // With repetitions, show only the aggregates (mean, median, stddev, cv) on the console, like
    // --benchmark_display_aggregates_only (which would hide the repetitions from us too); the
    // JSON file keeps every repetition.
    std::vector<Run> shown;
    for (const Run& r : runs) {
        if (r.run_type == Run::RT_Aggregate || r.repetitions <= 1 || r.error_occurred) shown.push_back(r);
    }
    if (!shown.empty()) ConsoleReporter::ReportRuns(shown);
}

void SummaryReporter::Finalize()
{
    ConsoleReporter::Finalize();
    std::ostringstream out;
    mSummarize(mResults, out);
    GetOutputStream() << out.str() << std::flush;
}

bool SummaryReporter::anyError() const
{
    for (const auto& [name, r] : mResults)
        if (r.error) return true;
    return false;
}

std::string machineLine()
{
    std::ostringstream s;
    s << "hardware threads: " << std::thread::hardware_concurrency();
    std::ifstream la("/proc/loadavg");
    std::string a, b, c;
    if (la >> a >> b >> c) s << ", load average: " << a << " " << b << " " << c;
    return s.str();
}

} // namespace sdfcloth::bench
