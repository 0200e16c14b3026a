#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

namespace sdfcloth {

/// Each thread's scratch for one chain solve at a time, room for the longest chain. It carries
/// nothing between solves (each writes what it reads), so which thread solves which chain
/// changes no bit.
struct ChainScratch {
    explicit ChainScratch(const ChainSet& chains)
    {
        std::size_t longest = 0;
        for (std::size_t k = 0; k < chains.chainCount(); ++k)
            longest = std::max<std::size_t>(longest, chains.vertexOffsets[k + 1] - chains.vertexOffsets[k] - 1);
        size = kChainScratchPerLink * longest;
    }
    std::size_t size = 0;
    tbb::enumerable_thread_specific<std::vector<double>> perThread;
    double* local()
    {
        std::vector<double>& v = perThread.local();
        if (v.size() < size) v.assign(size, 0.0);
        return v.data();
    }
};

namespace {

void checkCompliance(const char* who, float compliance)
{
    if (!std::isfinite(compliance) || compliance < 0.f)
        throw ValueError(std::string(who) + ": compliance must be finite and >= 0 m/N, got " +
                         std::to_string(compliance));
}

/// One XPBD iteration per substep cannot carry a large mass ratio across a constraint: the
/// light end takes all of every correction, and a vertex 1e4 times heavier than its neighbours
/// drags them along (the cloth around it stretches by a factor, not by a percent). So a pair's
/// inverse masses are brought within kMaxDistanceMassRatio of each other, the heavy end taking
/// a larger share than its mass says. Pairs within the ratio (all of a uniform cloth's) are
/// untouched, to the bit; a pinned end (w = 0) stays pinned.
void clampMassRatio(float& wa, float& wb)
{
    if (!(wa > 0.f) || !(wb > 0.f)) return;
    if (wa > kMaxDistanceMassRatio * wb) wb = wa / kMaxDistanceMassRatio;
    else if (wb > kMaxDistanceMassRatio * wa) wa = wb / kMaxDistanceMassRatio;
}

std::vector<float> restLengthsOf(const ClothModel& model, const std::vector<Edge>& pairs)
{
    std::vector<float> rest(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (pairs[k][0] >= model.vertexCount() || pairs[k][1] >= model.vertexCount())
            throw ValueError("distance constraints: pair " + std::to_string(k) + " is out of range");
        rest[k] = length(model.rest.positions[pairs[k][0]] - model.rest.positions[pairs[k][1]]);
    }
    return rest;
}

void checkVertexCount(const std::string& name, std::size_t builtFor, const ClothModel& model, const ClothState& state)
{
    if (state.x.size() != builtFor || model.invMass.size() != builtFor)
        throw ValueError(name + ": built for " + std::to_string(builtFor) + " vertices, given a state of " +
                         std::to_string(state.x.size()) + " and a model of " + std::to_string(model.invMass.size()));
}

/// Writes (P, 2) pairs and their (P) rest lengths in `order` (P indices into them), so the
/// sweep that follows streams through memory instead of gathering from all of it.
void sweepOrder(const std::vector<Edge>& pairs, const std::vector<float>& rest, const std::vector<std::uint32_t>& order,
                std::vector<Edge>* orderedPairs, std::vector<float>* orderedRest)
{
    orderedPairs->clear();
    orderedRest->clear();
    orderedPairs->reserve(order.size());
    orderedRest->reserve(order.size());
    for (const std::uint32_t k : order) {
        orderedPairs->push_back(pairs[k]);
        orderedRest->push_back(rest[k]);
    }
}

/// Colours (P, 2) pairs over vertexCount vertices (range-checking the indices) and writes the
/// pairs and their (P) rest lengths in colour order (sweepOrder).
Coloring colourOrder(const std::vector<Edge>& pairs, const std::vector<float>& rest, std::size_t vertexCount,
                     std::vector<Edge>* colouredPairs, std::vector<float>* colouredRest)
{
    Coloring coloring = colorConstraints(pairs.empty() ? nullptr : pairs.front().data(), pairs.size(), 2, vertexCount);
    sweepOrder(pairs, rest, coloring.order, colouredPairs, colouredRest);
    return coloring;
}

/// Splits (P, 2) pairs into chains (buildChains, which range-checks the indices) and writes the
/// pairs and their (P) rest lengths in chain link order (sweepOrder), so a chain's links are
/// contiguous.
ChainSet chainOrder(const std::vector<Edge>& pairs, const std::vector<float>& rest, const ClothModel& model,
                    const std::string& name, std::vector<Edge>* chainPairs, std::vector<float>* chainRest)
{
    if (model.rest.positions.size() != model.vertexCount())
        throw ValueError(name + ": model has " + std::to_string(model.rest.positions.size()) + " rest positions for " +
                         std::to_string(model.vertexCount()) + " vertices");
    ChainSet chains = buildChains(pairs.data(), pairs.size(), model.rest.positions.data(), model.vertexCount());
    sweepOrder(pairs, rest, chains.links, chainPairs, chainRest);
    return chains;
}

/// One Gauss-Seidel sweep: f(i) for every constraint i in colour order, each colour in
/// parallel. Within a colour no two constraints share a vertex, so each reads and writes only
/// its own positions: any split of the range gives the same bits.
template <class F>
void sweepColours(const Coloring& coloring, F&& f)
{
    for (std::size_t c = 0; c < coloring.colorCount(); ++c)
        tbb::parallel_for(tbb::blocked_range<std::size_t>(coloring.offsets[c], coloring.offsets[c + 1], 256),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                          });
}

/// One chain sweep: f(vertices, vertexCount, firstLink, scratch) for every chain, batch by
/// batch, each batch in parallel. A batch's chains share no vertex: any split gives the same bits.
template <class F>
void sweepChains(const ChainSet& chains, ChainScratch& scratch, F&& f)
{
    for (std::size_t b = 0; b < chains.batchCount(); ++b)
        tbb::parallel_for(tbb::blocked_range<std::size_t>(chains.batchOffsets[b], chains.batchOffsets[b + 1], 4),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              double* sc = scratch.local();
                              for (std::size_t k = r.begin(); k != r.end(); ++k) {
                                  const std::size_t v0 = chains.vertexOffsets[k];
                                  f(chains.vertices.data() + v0, chains.vertexOffsets[k + 1] - v0, chains.linkOffset(k),
                                    sc);
                              }
                          });
}

} // namespace

const char* toString(DistanceSolver s)
{
    return s == DistanceSolver::Chains ? "chains" : "gauss-seidel";
}

DistanceEffect::DistanceEffect(const ClothModel& model, std::vector<Edge> pairs, std::vector<float> restLengths,
                               float compliance, std::string name, std::string what, int iterations,
                               DistanceSolver solver)
    : mPairs(std::move(pairs)), mRest(std::move(restLengths)), mCompliance(compliance), mName(std::move(name)),
      mWhat(std::move(what)), mVertexCount(model.vertexCount()), mIterations(iterations), mSolver(solver)
{
    checkCompliance(mName.c_str(), compliance);
    if (iterations < 1) throw ValueError(mName + ": iterations must be >= 1, got " + std::to_string(iterations));
    if (mRest.size() != mPairs.size())
        throw ValueError(mName + ": " + std::to_string(mPairs.size()) + " pairs but " +
                         std::to_string(mRest.size()) + " rest lengths");
    if (model.invMass.size() != mVertexCount)
        throw ValueError(mName + ": model has " + std::to_string(model.invMass.size()) + " inverse masses for " +
                         std::to_string(mVertexCount) + " vertices");
    for (std::size_t k = 0; k < mPairs.size(); ++k) {
        if (mPairs[k][0] == mPairs[k][1])
            throw ValueError(mName + ": pair " + std::to_string(k) + " joins vertex " +
                             std::to_string(mPairs[k][0]) + " to itself");
        if (!std::isfinite(mRest[k]) || mRest[k] < 0.f)
            throw ValueError(mName + ": rest length " + std::to_string(k) + " must be finite and >= 0 m");
    }
    // Either also range-checks the indices.
    if (mSolver == DistanceSolver::Chains) {
        mChains = chainOrder(mPairs, mRest, model, mName, &mSweepPairs, &mSweepRest);
        mScratch = std::make_unique<ChainScratch>(mChains);
    } else {
        mColoring = colourOrder(mPairs, mRest, mVertexCount, &mSweepPairs, &mSweepRest);
    }
    mLambda.assign(mPairs.size(), 0.f);
}

DistanceEffect::~DistanceEffect() = default;

std::string DistanceEffect::describe() const
{
    char buf[224];
    const std::string its = mIterations > 1 ? ", " + std::to_string(mIterations) + " iterations" : "";
    if (mSolver == DistanceSolver::Chains)
        std::snprintf(buf, sizeof buf, "%s: %zu %s, compliance %g m/N, %zu chains in %zu batches%s", mName.c_str(),
                      mPairs.size(), mWhat.c_str(), double(mCompliance), mChains.chainCount(), mChains.batchCount(),
                      its.c_str());
    else
        std::snprintf(buf, sizeof buf, "%s: %zu %s, compliance %g m/N, %zu colours%s", mName.c_str(), mPairs.size(),
                      mWhat.c_str(), double(mCompliance), mColoring.colorCount(), its.c_str());
    return buf;
}

void DistanceEffect::project(const ClothModel& model, ClothState& state, const SubstepContext& ctx)
{
    checkVertexCount(mName, mVertexCount, model, state);
    Vec3f* x = state.x.data();
    const float* w = model.invMass.data();
    const float alpha = mCompliance, h = ctx.h;
    // Iterated within a substep (sweeps of its own, or the solver's iterations of a long
    // substep): carry each pair's multiplier between the iterations (XPBD proper, so the
    // compliance means the same). A single iteration starts every multiplier at 0, which gives
    // the same bits without touching mLambda.
    float* lambda = nullptr;
    if (ctx.iterations > 1 || mIterations > 1 || mSolver == DistanceSolver::Chains) {
        if (ctx.iteration == 0) std::fill(mLambda.begin(), mLambda.end(), 0.f);
        lambda = mLambda.data();
    }
    if (mSolver == DistanceSolver::Chains) {
        for (int sweep = 0; sweep < mIterations; ++sweep)
            sweepChains(mChains, *mScratch, [&](const std::uint32_t* v, std::size_t n, std::size_t l0, double* sc) {
                chainDistanceSolve(v, n, x, w, mSweepRest.data() + l0, lambda + l0, alpha, h, sc);
            });
        return;
    }
    for (int sweep = 0; sweep < mIterations; ++sweep) {
        sweepColours(mColoring, [&](std::size_t i) {
            const std::uint32_t a = mSweepPairs[i][0], b = mSweepPairs[i][1];
            float wa = w[a], wb = w[b];
            clampMassRatio(wa, wb);
            float none = 0.f;
            const Correction2 d =
                distanceCorrection(x[a], x[b], wa, wb, mSweepRest[i], alpha, h, lambda ? lambda[i] : none);
            x[a] += d.dx0;
            x[b] += d.dx1;
        });
    }
}

std::unique_ptr<DistanceEffect> makeStretchEffect(const ClothModel& model, float compliance, int iterations,
                                                  DistanceSolver solver)
{
    checkCompliance("stretch", compliance);
    std::vector<float> rest = restLengthsOf(model, model.edges);
    return std::make_unique<DistanceEffect>(model, model.edges, std::move(rest), compliance, "stretch", "edges",
                                            iterations, solver);
}

StrainLimitEffect::StrainLimitEffect(const ClothModel& model, float maxStrain, DistanceSolver solver)
    : mMaxStrain(maxStrain), mVertexCount(model.vertexCount()), mSolver(solver)
{
    if (!std::isfinite(maxStrain) || !(maxStrain > 0.f))
        throw ValueError("strain limit: the largest strain must be finite and > 0, got " + std::to_string(maxStrain));
    std::vector<float> rest = restLengthsOf(model, model.edges);
    if (mSolver == DistanceSolver::Chains) {
        mChains = chainOrder(model.edges, rest, model, "strain limit", &mSweepPairs, &mSweepRest);
        mScratch = std::make_unique<ChainScratch>(mChains);
    } else {
        mColoring = colourOrder(model.edges, rest, mVertexCount, &mSweepPairs, &mSweepRest);
    }
}

StrainLimitEffect::~StrainLimitEffect() = default;

std::string StrainLimitEffect::describe() const
{
    char buf[160];
    const int n = std::snprintf(buf, sizeof buf, "strain limit: %zu edges at most %g %% longer than at rest, %d sweeps",
                                mSweepPairs.size(), double(mMaxStrain) * 100.0, kStrainLimitSweeps);
    const std::size_t used = std::size_t(std::max(0, std::min(n, int(sizeof buf) - 1)));
    if (mSolver == DistanceSolver::Chains)
        std::snprintf(buf + used, sizeof buf - used, ", %zu chains in %zu batches", mChains.chainCount(),
                      mChains.batchCount());
    else
        std::snprintf(buf + used, sizeof buf - used, ", %zu colours", mColoring.colorCount());
    return buf;
}

void StrainLimitEffect::project(const ClothModel& model, ClothState& state, const SubstepContext&)
{
    checkVertexCount("strain limit", mVertexCount, model, state);
    limit(model, state, nullptr);
}

void StrainLimitEffect::solveVelocities(const ClothModel& model, ClothState& state, const SubstepContext& ctx)
{
    checkVertexCount("strain limit", mVertexCount, model, state);
    if (!limit(model, state, &mBefore)) return;
    const float invH = 1.f / ctx.h;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, state.x.size(), 2048), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) state.v[i] += (state.x[i] - mBefore[i]) * invH;
    });
}

bool StrainLimitEffect::limit(const ClothModel& model, ClothState& state, std::vector<Vec3f>* before)
{
    Vec3f* x = state.x.data();
    const float* w = model.invMass.data();
    // Most substeps leave every edge within the limit. One pass (the kernel's own test) finds
    // that and skips the sweeps, whose colour-by-colour launches cost more than the tests on a
    // small cloth; the result is the same bits either way.
    const bool anyOver = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, mSweepPairs.size(), 16384), false,
        [&](const tbb::blocked_range<std::size_t>& r, bool found) {
            for (std::size_t i = r.begin(); i != r.end() && !found; ++i) {
                const std::uint32_t a = mSweepPairs[i][0], b = mSweepPairs[i][1];
                Correction2 unused;
                found = strainLimitCorrection(x[a], x[b], 1.f, 1.f, mSweepRest[i], mMaxStrain, &unused);
            }
            return found;
        },
        [](bool p, bool q) { return p || q; });
    if (!anyOver) return false;
    if (before) *before = state.x;
    if (mSolver == DistanceSolver::Chains) {
        for (int sweep = 0; sweep < kStrainLimitSweeps; ++sweep)
            sweepChains(mChains, *mScratch, [&](const std::uint32_t* v, std::size_t n, std::size_t l0, double* sc) {
                chainStrainLimitSolve(v, n, x, w, mSweepRest.data() + l0, mMaxStrain, sc);
            });
        return true;
    }
    for (int sweep = 0; sweep < kStrainLimitSweeps; ++sweep) {
        sweepColours(mColoring, [&](std::size_t i) {
            const std::uint32_t a = mSweepPairs[i][0], b = mSweepPairs[i][1];
            float wa = w[a], wb = w[b];
            clampMassRatio(wa, wb);
            Correction2 d;
            if (!strainLimitCorrection(x[a], x[b], wa, wb, mSweepRest[i], mMaxStrain, &d)) return;
            x[a] += d.dx0;
            x[b] += d.dx1;
        });
    }
    return true;
}

std::unique_ptr<DistanceEffect> makeShearEffect(const ClothModel& model, float compliance, int iterations,
                                                DistanceSolver solver)
{
    checkCompliance("shear", compliance);
    const int rows = model.gridRows, cols = model.gridColumns;
    if (rows < 2 || cols < 2 || std::size_t(rows) * std::size_t(cols) != model.vertexCount())
        throw ValueError("shear: needs a grid model (gridRows, gridColumns >= 2 with rows * columns = " +
                         std::to_string(model.vertexCount()) + " vertices), got " + std::to_string(rows) + " x " +
                         std::to_string(cols));
    auto key = [](std::uint32_t a, std::uint32_t b) {
        if (a > b) std::swap(a, b);
        return (std::uint64_t(a) << 32) | b;
    };
    std::unordered_set<std::uint64_t> edges;
    edges.reserve(model.edges.size() * 2);
    for (const Edge& e : model.edges) edges.insert(key(e[0], e[1]));

    std::vector<Edge> pairs;
    pairs.reserve(std::size_t(rows - 1) * std::size_t(cols - 1));
    for (int r = 0; r + 1 < rows; ++r)
        for (int c = 0; c + 1 < cols; ++c) {
            const std::uint32_t v00 = std::uint32_t(r * cols + c), v01 = v00 + 1;
            const std::uint32_t v10 = v00 + std::uint32_t(cols), v11 = v10 + 1;
            // Both diagonals of the quad, minus the one the triangulation already made an edge.
            for (const Edge& d : {Edge{v00, v11}, Edge{v01, v10}})
                if (!edges.count(key(d[0], d[1]))) pairs.push_back({std::min(d[0], d[1]), std::max(d[0], d[1])});
        }
    std::vector<float> rest = restLengthsOf(model, pairs);
    return std::make_unique<DistanceEffect>(model, std::move(pairs), std::move(rest), compliance, "shear",
                                            "diagonals", iterations, solver);
}

} // namespace sdfcloth
