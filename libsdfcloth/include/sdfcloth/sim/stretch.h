// Stretch and shear: XPBD distance constraints between vertex pairs, projected colour by
// colour (cloth/coloring.h) so the result does not depend on the thread count.
#pragma once

#include <sdfcloth/cloth/chains.h>
#include <sdfcloth/cloth/coloring.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>

#include <memory>
#include <string>
#include <vector>

namespace sdfcloth {

/// The largest ratio of the two inverse masses a distance constraint projects with (the
/// heavier end is treated as at most this many times heavier than the lighter): see
/// DistanceEffect::project.
constexpr float kMaxDistanceMassRatio = 100.f;

/// Per-thread scratch of the chain solves (defined in stretch.cpp; sized to the longest chain).
struct ChainScratch;

/// How a DistanceEffect sweeps its constraints (docs/method.md, "Stretch solve").
enum class DistanceSolver {
    /// Chains (cloth/chains.h): each straight run of pairs solved together by one tridiagonal
    /// solve, batch by batch; a sweep carries a correction along a whole row or column.
    Chains,
    /// Gauss-Seidel over single pairs, colour by colour (cloth/coloring.h).
    GaussSeidel,
};
/// "chains", "gauss-seidel".
const char* toString(DistanceSolver s);
/// The solver stretch, shear and the strain limit take unless told otherwise (the scene's
/// "solver" keys, the constructors and factories below).
constexpr DistanceSolver kDefaultDistanceSolver = DistanceSolver::Chains;

/// Distance constraints C_k = |x_a - x_b| - rest_k between (P, 2) vertex pairs, one shared
/// compliance. Joins the Constraints phase: one XPBD iteration per substep.
class DistanceEffect : public Effect {
public:
    /// pairs: (P, 2) vertex indices < model.vertexCount(), a != b; restLengths: (P) metres,
    /// finite and >= 0; compliance: m/N (0 = inextensible), finite and >= 0. name: what
    /// name() returns ("stretch", "shear"); `what` names the pairs in describe() ("edges").
    /// Throws ValueError on any of these being out of range or inconsistent.
    /// iterations (>= 1): sweeps per projection (see project()); solver: how a sweep goes.
    DistanceEffect(const ClothModel& model, std::vector<Edge> pairs, std::vector<float> restLengths,
                   float compliance, std::string name = "distance", std::string what = "pairs", int iterations = 1,
                   DistanceSolver solver = kDefaultDistanceSolver);
    ~DistanceEffect() override;

    std::string name() const override { return mName; }
    /// e.g. "stretch: 840 edges, compliance 0 m/N, 7 colours" (Gauss-Seidel) or "stretch: 840
    /// edges, compliance 0 m/N, 61 chains in 3 batches" (chains).
    std::string describe() const override;
    unsigned phases() const override { return Constraints; }
    /// `iterations` sweeps, writing into state.x, the multipliers carried from sweep to sweep
    /// (XPBD proper). Gauss-Seidel: over the colours in order, each colour in parallel (its
    /// constraints share no vertex). Chains: over the batches in order, each batch's chains in
    /// parallel (they share no vertex), each by chainDistanceSolve with the true inverse masses
    /// (a direct solve carries any mass ratio along its chain). Bitwise identical at any thread
    /// count. Where the solver iterates the Constraints phase (a substep longer than
    /// kMaxOneIterationSubstepS), the multipliers are carried between its iterations (XPBD
    /// proper, so the compliance keeps its meaning). Gauss-Seidel: a pair whose inverse masses differ by more than kMaxDistanceMassRatio is projected
    /// as if the heavy end were only that much heavier (one iteration cannot carry a larger ratio:
    /// the light end would take every correction and the cloth around a heavy vertex would
    /// stretch without bound); momentum is then not conserved within that pair. Throws
    /// ValueError when the state or model does not have this effect's vertex count.
    void project(const ClothModel& model, ClothState& state, const SubstepContext& ctx) override;

    const std::vector<Edge>& pairs() const { return mPairs; }
    const std::vector<float>& restLengths() const { return mRest; }
    float compliance() const { return mCompliance; }
    int iterations() const { return mIterations; }
    DistanceSolver solver() const { return mSolver; }
    /// The colouring (Gauss-Seidel; empty for chains).
    const Coloring& coloring() const { return mColoring; }
    /// The chains (chains; empty for Gauss-Seidel).
    const ChainSet& chains() const { return mChains; }

private:
    std::vector<Edge> mPairs;
    std::vector<float> mRest;
    float mCompliance;
    std::string mName, mWhat;
    std::size_t mVertexCount;
    int mIterations;
    DistanceSolver mSolver;
    Coloring mColoring;                     // Gauss-Seidel
    ChainSet mChains;                       // chains
    std::unique_ptr<ChainScratch> mScratch; // chains
    // The pairs and rest lengths again, in sweep order (colour order, or chain link order): a
    // sweep then streams through memory instead of gathering from all of it, which on a
    // 1M-vertex cloth (3M pairs, 36 MB) is what decides the speed.
    std::vector<Edge> mSweepPairs;
    std::vector<float> mSweepRest;
    std::vector<float> mLambda; // (P) multipliers of the current substep, colour or link order (scratch)
};

/// Sweeps of the strain limit per substep (docs/method.md, "Strain limit").
constexpr int kStrainLimitSweeps = 2;

/// A strain limit on every model edge: |x_a - x_b| <= (1 + maxStrain) rest_k, rest lengths from
/// model.rest, projected rigidly in kStrainLimitSweeps sweeps: by chains (chainStrainLimitSolve,
/// batch by batch) or Gauss-Seidel (strainLimitCorrection, colour by colour); bitwise identical
/// at any thread count. Joins the Constraints phase and the Velocities phase; the scene builds
/// it after the colliders, so an edge that a contact's push or friction left stretched past the
/// limit is pulled back before the velocities are taken from the positions, and again after
/// the colliders' velocity passes (which move contact points too). Gauss-Seidel projects pairs
/// with the inverse masses clamped as DistanceEffect does (kMaxDistanceMassRatio); pinned ends
/// stay put. An edge within the limit is not touched.
class StrainLimitEffect : public Effect {
public:
    /// maxStrain: a fraction (0.08 = 8 %), finite and > 0. Throws ValueError otherwise.
    StrainLimitEffect(const ClothModel& model, float maxStrain, DistanceSolver solver = kDefaultDistanceSolver);
    ~StrainLimitEffect() override;

    std::string name() const override { return "strain_limit"; }
    /// e.g. "strain limit: 840 edges at most 8 % longer than at rest, 2 sweeps, 7 colours" (or
    /// ", 61 chains in 3 batches").
    std::string describe() const override;
    /// Constraints (after the colliders' projection), and again in Velocities: after what the
    /// colliders' velocity passes move ("split" lands points and applies friction as position
    /// changes there), with the velocities given the same change over h.
    unsigned phases() const override { return Constraints | Velocities; }
    /// Throws ValueError when the state or model does not have this effect's vertex count.
    void project(const ClothModel& model, ClothState& state, const SubstepContext& ctx) override;
    void solveVelocities(const ClothModel& model, ClothState& state, const SubstepContext& ctx) override;

    float maxStrain() const { return mMaxStrain; }
    DistanceSolver solver() const { return mSolver; }

private:
    float mMaxStrain;
    std::size_t mVertexCount;
    DistanceSolver mSolver;
    Coloring mColoring;            // Gauss-Seidel
    std::vector<Edge> mSweepPairs; // model.edges in sweep order (colour order, or chain link order)
    std::vector<float> mSweepRest;
    ChainSet mChains;              // chains
    std::unique_ptr<ChainScratch> mScratch; // chains
    std::vector<Vec3f> mBefore;    // (V) positions before the Velocities-phase limit

    /// The limit on state.x; false (x untouched) where no edge is over it. before (optional)
    /// receives x as it was, where the limit acts.
    bool limit(const ClothModel& model, ClothState& state, std::vector<Vec3f>* before);
};

/// Stretch: one distance constraint per model edge (model.edges), rest lengths from
/// model.rest. compliance in m/N. Throws ValueError for compliance < 0 or non-finite.
std::unique_ptr<DistanceEffect> makeStretchEffect(const ClothModel& model, float compliance, int iterations = 1,
                                                  DistanceSolver solver = kDefaultDistanceSolver);

/// Shear: distance constraints along the diagonals of a grid model's quads (vertex
/// r * gridColumns + c) that are not already edges. makeRectangleMesh splits each quad along one
/// diagonal, which stretch already holds, so this adds the other one per quad:
/// (gridRows - 1) * (gridColumns - 1) constraints. compliance in m/N.
/// Throws ValueError for a model without a grid (gridRows or gridColumns < 2, or
/// gridRows * gridColumns != vertexCount) or a compliance < 0 or non-finite.
std::unique_ptr<DistanceEffect> makeShearEffect(const ClothModel& model, float compliance, int iterations = 1,
                                                DistanceSolver solver = kDefaultDistanceSolver);

} // namespace sdfcloth
