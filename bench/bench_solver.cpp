// bench_solver: Solver::step throughput against a plain serial Gauss-Seidel loop over the same
// constraints, and the cost of each effect a scene can ask for.
//
// Cloths: square rectangles (makeRectangleModel, 1 m x 1 m, horizontal at y = 1) of 100x100
// (10k), 316x316 (100k) and 1000x1000 (1M) vertices; two corners pinned. Smoke mode
// (SDFCLOTH_BENCH_SMOKE=1): a 20x20 cloth only. Every step is 5 substeps of dt = 0.01 s.
//
//   Solver/<cloth>/ours/t<T>   Solver::step with pins + gravity + stretch (compliance 1e-8 m/N)
//                              + dihedral bending (1e-2 rad^2/(N m)), under
//                              tbb::global_control(max_allowed_parallelism, T), T = 1, 2
//   Solver/<cloth>/serial      the loop a user would write: the same edges, hinges, rest values,
//                              compliances and inverse masses (read from the effects above), per
//                              substep: gravity, predict, one pass over the stretch constraints in
//                              index order (distanceCorrection), one pass over the hinges in index
//                              order (dihedralBendingCorrection), v = (x - xPrev) / h. One thread.
//   Effects/<cloth>/<row>/t<T> Solver::step on the 100k cloth (smoke: the tiny one), no pins,
//                              each row adding one effect to the row before:
//                              a none, b gravity, c +stretch, d +shear, e +bending (dihedral),
//                              f +damping, g +wind, h +sphere collider (analytic SphereSdf);
//                              b2 = gravity + stretch built on its own (the same list as c);
//                              e2 = (d) + isometric bending instead of dihedral (against e).
// The state keeps evolving across iterations (the cloth falls, swings, hits the sphere); a
// non-finite position fails the benchmark.
#include "common.h"

#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/damping.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/pins.h>
#include <sdfcloth/sim/solver.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/sim/wind.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace sdfcloth;
using namespace sdfcloth::bench;

constexpr float kDt = 0.01f;
constexpr int kSubsteps = 5;
constexpr float kStretchCompliance = 1e-8f;
constexpr float kBendCompliance = 1e-2f;
constexpr float kDensity = 0.2f; // kg/m^2

struct ClothSize {
    std::string name;
    int side;
};

std::vector<ClothSize> clothSizes()
{
    if (smokeMode()) return {{"tiny", 20}};
    return {{"10k", 100}, {"100k", 316}, {"1M", 1000}};
}
std::string effectsCloth() { return smokeMode() ? "tiny" : "100k"; }
int sideOf(const std::string& name)
{
    for (const auto& c : clothSizes())
        if (c.name == name) return c.side;
    return 20;
}

ClothModel makeCloth(int side)
{
    RectangleSettings rs;
    rs.columns = rs.rows = side;
    return makeRectangleModel(rs, kDensity);
}

bool allFinite(const ClothState& s)
{
    for (const Vec3f& p : s.x)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
}

/// Pins + gravity + stretch + bending on a fresh model of `side`^2 vertices.
std::unique_ptr<Solver> makeFullSolver(int side)
{
    ClothModel m = makeCloth(side);
    std::vector<std::unique_ptr<Effect>> fx;
    fx.push_back(makePinEffect(m, {0u, std::uint32_t(side - 1)}));
    fx.push_back(makeGravityEffect());
    fx.push_back(makeStretchEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
    fx.push_back(makeBendingEffect(m, kBendCompliance, BendingModel::Dihedral));
    return std::make_unique<Solver>(std::move(m), std::move(fx), SolverSettings{kSubsteps});
}

/// Constraint counts of the full solver, for projections/s.
std::map<std::string, std::pair<std::size_t, std::size_t>> gCounts; // cloth -> (edges, hinges)

// ---- the serial reference ------------------------------------------------------------------

struct SerialCloth {
    std::vector<float> w;
    std::vector<Edge> edges;
    std::vector<float> rest;
    std::vector<std::array<std::uint32_t, 4>> hinges;
    std::vector<float> restAngle;
    float stretchCompliance = 0, bendCompliance = 0;
};

SerialCloth serialFrom(const Solver& s)
{
    SerialCloth c;
    c.w = s.model().invMass;
    for (const auto& e : s.effects()) {
        if (const auto* d = dynamic_cast<const DistanceEffect*>(e.get())) {
            c.edges = d->pairs(), c.rest = d->restLengths(), c.stretchCompliance = d->compliance();
        } else if (const auto* b = dynamic_cast<const BendingEffect*>(e.get())) {
            c.hinges = b->hinges(), c.restAngle = b->restAngles(), c.bendCompliance = b->compliance();
        }
    }
    return c;
}

void serialStep(const SerialCloth& c, ClothState& s, float dt, int substeps)
{
    const float h = dt / float(substeps), invH = 1.f / h;
    const Vec3f dv = Vec3f(0.f, -9.81f, 0.f) * h;
    const std::size_t n = s.x.size();
    Vec3f* x = s.x.data();
    for (int k = 0; k < substeps; ++k) {
        for (std::size_t i = 0; i < n; ++i)
            if (c.w[i] > 0.f) s.v[i] += dv;
        for (std::size_t i = 0; i < n; ++i) {
            s.xPrev[i] = x[i];
            if (c.w[i] > 0.f) x[i] += s.v[i] * h;
        }
        for (std::size_t e = 0; e < c.edges.size(); ++e) {
            const std::uint32_t a = c.edges[e][0], b = c.edges[e][1];
            const Correction2 d = distanceCorrection(x[a], x[b], c.w[a], c.w[b], c.rest[e], c.stretchCompliance, h);
            x[a] += d.dx0;
            x[b] += d.dx1;
        }
        for (std::size_t j = 0; j < c.hinges.size(); ++j) {
            const auto& hg = c.hinges[j];
            const std::array<Vec3f, 4> p{x[hg[0]], x[hg[1]], x[hg[2]], x[hg[3]]};
            const std::array<float, 4> w{c.w[hg[0]], c.w[hg[1]], c.w[hg[2]], c.w[hg[3]]};
            const Correction4 d = dihedralBendingCorrection(p, w, c.restAngle[j], c.bendCompliance, h);
            for (int q = 0; q < 4; ++q) x[hg[q]] += d.dx[q];
        }
        for (std::size_t i = 0; i < n; ++i) s.v[i] = (x[i] - s.xPrev[i]) * invH;
    }
    s.time += double(dt);
}

// ---- benchmarks ----------------------------------------------------------------------------

void setCounters(benchmark::State& state, std::size_t vertices, std::size_t projectionsPerSubstep)
{
    const double it = double(state.iterations());
    state.SetItemsProcessed(std::int64_t(it * double(vertices) * kSubsteps));
    state.counters["steps_s"] = benchmark::Counter(it, benchmark::Counter::kIsRate);
    state.counters["Mvsub_s"] =
        benchmark::Counter(it * double(vertices) * kSubsteps * 1e-6, benchmark::Counter::kIsRate);
    if (projectionsPerSubstep)
        state.counters["Mproj_s"] = benchmark::Counter(it * double(projectionsPerSubstep) * kSubsteps * 1e-6,
                                                       benchmark::Counter::kIsRate);
}

void BM_Ours(benchmark::State& state, int side, std::string cloth, int threads)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    auto solver = makeFullSolver(side);
    const SerialCloth c = serialFrom(*solver);
    gCounts[cloth] = {c.edges.size(), c.hinges.size()};
    ClothState s = makeRestState(solver->model());
    for (auto _ : state) {
        solver->step(s, kDt);
        benchmark::ClobberMemory();
    }
    if (!allFinite(s)) state.SkipWithError("non-finite positions");
    setCounters(state, s.x.size(), c.edges.size() + c.hinges.size());
}

void BM_Serial(benchmark::State& state, int side, std::string cloth)
{
    const auto solver = makeFullSolver(side); // only for its constraints
    const SerialCloth c = serialFrom(*solver);
    gCounts[cloth] = {c.edges.size(), c.hinges.size()};
    ClothState s = makeRestState(solver->model());
    for (auto _ : state) {
        serialStep(c, s, kDt, kSubsteps);
        benchmark::ClobberMemory();
    }
    if (!allFinite(s)) state.SkipWithError("non-finite positions");
    setCounters(state, s.x.size(), c.edges.size() + c.hinges.size());
}

const char* const kRows[] = {"a_none", "b_gravity", "c_stretch", "d_shear", "e_bending",
                             "f_damping", "g_wind", "h_collider", "b2_gravity_stretch", "e2_isometric"};
const char* rowLabel(const std::string& r)
{
    static const std::map<std::string, const char*> labels{
        {"a_none", "(a) no effects"},
        {"b_gravity", "(b) gravity"},
        {"c_stretch", "(c) + stretch"},
        {"d_shear", "(d) + shear"},
        {"e_bending", "(e) + bending (dihedral)"},
        {"f_damping", "(f) + damping"},
        {"g_wind", "(g) + wind"},
        {"h_collider", "(h) + sphere collider"},
        {"b2_gravity_stretch", "(b') gravity + stretch, built alone"},
        {"e2_isometric", "(e') (d) + bending (isometric) instead"}};
    return labels.at(r);
}

std::unique_ptr<Solver> makeRowSolver(int side, const std::string& row)
{
    ClothModel m = makeCloth(side);
    std::vector<std::unique_ptr<Effect>> fx;
    if (row == "b2_gravity_stretch") {
        fx.push_back(makeGravityEffect());
        fx.push_back(makeStretchEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
    } else if (row == "e2_isometric") {
        fx.push_back(makeGravityEffect());
        fx.push_back(makeStretchEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
        fx.push_back(makeShearEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
        fx.push_back(makeBendingEffect(m, kBendCompliance, BendingModel::Isometric));
    } else {
        int level = 0;
        for (const char* r : kRows) {
            if (row == r) break;
            ++level;
        }
        if (level >= 1) fx.push_back(makeGravityEffect());
        if (level >= 2) fx.push_back(makeStretchEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
        if (level >= 3) fx.push_back(makeShearEffect(m, kStretchCompliance, 1, DistanceSolver::GaussSeidel));
        if (level >= 4) fx.push_back(makeBendingEffect(m, kBendCompliance, BendingModel::Dihedral));
        if (level >= 5) fx.push_back(makeDampingEffect(0.1f));
        if (level >= 6) fx.push_back(makeWindEffect(m, Vec3f(3.f, 0.f, 1.f), 1.f, 0.5f, 1.2f));
        if (level >= 7) {
            ColliderSettings cs;
            cs.label = "sphere";
            fx.push_back(makeVertexColliderEffect(
                m, std::make_shared<SphereSdf>(Vec3f(0.f, 0.75f, 0.f), 0.2f), cs));
        }
    }
    return std::make_unique<Solver>(std::move(m), std::move(fx), SolverSettings{kSubsteps});
}

void BM_Effects(benchmark::State& state, int side, std::string row, int threads)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    auto solver = makeRowSolver(side, row);
    ClothState s = makeRestState(solver->model());
    for (auto _ : state) {
        solver->step(s, kDt);
        benchmark::ClobberMemory();
    }
    if (!allFinite(s)) state.SkipWithError("non-finite positions");
    setCounters(state, s.x.size(), 0);
}

std::string oursName(const std::string& cloth, int t) { return "Solver/" + cloth + "/ours/t" + std::to_string(t); }
std::string serialName(const std::string& cloth) { return "Solver/" + cloth + "/serial"; }
std::string rowName(const std::string& cloth, const std::string& row, int t)
{
    return "Effects/" + cloth + "/" + row + "/t" + std::to_string(t);
}

std::string signedMs(double s, double base)
{
    if (!(s > 0) || !(base > 0)) return "-";
    char b[48];
    std::snprintf(b, sizeof b, "%+.3f", s - base);
    return b;
}

std::string fmt(const char* f, double v)
{
    if (!(v > 0)) return "-";
    char b[48];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void summarize(const std::map<std::string, SummaryReporter::Result>& results, std::ostream& out)
{
    const auto secs = [&](const std::string& n) -> double {
        const auto it = results.find(n);
        return it == results.end() || it->second.error ? 0.0 : it->second.bestSeconds();
    };
    out << "\n== bench_solver summary (best of the repetitions; " << kSubsteps << " substeps, dt " << kDt
        << " s) ==\n"
        << machineLine() << "\n";
    out << "\nThroughput: pins + gravity + stretch + dihedral bending. proj = constraint projections "
           "(stretch + bending) per substep x substeps.\n\n"
        << "| cloth | vertices | constraints | variant | threads | ms/step | steps/s | M vertex-substeps/s "
           "| M proj/s | M proj/s per core | / serial |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& c : clothSizes()) {
        const std::size_t v = std::size_t(c.side) * std::size_t(c.side);
        const auto counts = gCounts.count(c.name) ? gCounts.at(c.name) : std::pair<std::size_t, std::size_t>{0, 0};
        const double proj = double(counts.first + counts.second) * kSubsteps;
        const double serial = secs(serialName(c.name));
        const auto row = [&](const std::string& variant, int t, double sec) {
            if (!(sec > 0)) return;
            out << "| " << c.name << " | " << v << " | " << counts.first << " + " << counts.second << " | " << variant
                << " | " << t << " | " << fmt("%.2f", sec * 1e3) << " | " << fmt("%.1f", 1.0 / sec) << " | "
                << fmt("%.1f", double(v) * kSubsteps / sec * 1e-6) << " | " << fmt("%.1f", proj / sec * 1e-6)
                << " | " << fmt("%.1f", proj / sec * 1e-6 / t) << " | "
                << (serial > 0 ? fmt("%.2fx", serial / sec) : std::string("-")) << " |\n";
        };
        row("serial Gauss-Seidel", 1, serial);
        row("ours", 1, secs(oursName(c.name, 1)));
        row("ours", 2, secs(oursName(c.name, 2)));
    }
    const std::string ec = effectsCloth();
    out << "\nPer-effect cost, " << ec << " cloth (" << sideOf(ec) << "x" << sideOf(ec)
        << "), no pins; each row adds one effect to the row above.\n\n"
        << "| row | ms/step t1 | +ms t1 | ms/step t2 | +ms t2 |\n|---|---|---|---|---|\n";
    double prev[3] = {0, 0, 0};
    for (const std::string r : kRows) {
        out << "| " << rowLabel(r);
        for (int t : {1, 2}) {
            const double s = secs(rowName(ec, r, t)) * 1e3;
            const bool alone = r == "b2_gravity_stretch" || r == "e2_isometric";
            const char* against = r == "b2_gravity_stretch" ? "c_stretch" : "d_shear";
            const double base = alone ? secs(rowName(ec, against, t)) * 1e3 : prev[t];
            out << " | " << fmt("%.3f", s) << " | ";
            if (r == "a_none") out << "-";
            else if (r == "b2_gravity_stretch") out << signedMs(s, base) << " vs (c)";
            else if (r == "e2_isometric") out << signedMs(s, base) << " vs (d)";
            else out << signedMs(s, base);
            if (!alone) prev[t] = s;
        }
        out << " |\n";
    }
    for (const auto& [name, r] : results)
        if (r.error) out << "ERROR " << name << ": " << r.errorMessage << "\n";
    out << "targets: ours(1 thread) >= serial per core; ours(2 threads) >= 1.6x serial on the 100k cloth\n";
}

} // namespace

int main(int argc, char** argv)
{
    const auto consoleOptions = SummaryReporter::optionsFromArgs(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    for (const auto& c : clothSizes()) {
        benchmark::RegisterBenchmark(serialName(c.name).c_str(), BM_Serial, c.side, c.name)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
        for (int t : {1, 2})
            benchmark::RegisterBenchmark(oursName(c.name, t).c_str(), BM_Ours, c.side, c.name, t)
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
    }
    const std::string ec = effectsCloth();
    for (const std::string r : kRows)
        for (int t : {1, 2})
            benchmark::RegisterBenchmark(rowName(ec, r, t).c_str(), BM_Effects, sideOf(ec), r, t)
                ->UseRealTime()
                ->Unit(benchmark::kMillisecond);
    SummaryReporter reporter(summarize, consoleOptions);
    const std::size_t ran = benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    if (ran == 0) std::fprintf(stderr, "no benchmark matched the filter\n");
    return ran == 0 || reporter.anyError() ? 1 : 0;
}
