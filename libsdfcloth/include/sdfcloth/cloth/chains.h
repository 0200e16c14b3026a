// Distance constraints grouped into chains (simple paths through the cloth), so that a chain's
// constraints are solved together: one tridiagonal solve per chain carries a correction from
// one end of the chain to the other in a single sweep, where a Gauss-Seidel sweep over single
// edges moves it one or two edges.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sdfcloth {

/// Pairs split into chains, and the chains into batches whose chains share no vertex (so a
/// batch's chains can be solved in parallel with the same bits at any thread count).
///
/// Chain k has the vertices vertices[vertexOffsets[k] .. vertexOffsets[k + 1]) in path order
/// (at least 2) and the links links[vertexOffsets[k] - k .. vertexOffsets[k + 1] - k - 1):
/// link j of the chain is the input pair joining its vertices j and j + 1. Batch b holds the
/// chains [batchOffsets[b], batchOffsets[b + 1]). Every input pair is the link of exactly one
/// chain.
struct ChainSet {
    std::vector<std::uint32_t> vertices;      ///< chain vertices, path order, chain after chain
    std::vector<std::uint32_t> vertexOffsets; ///< chainCount() + 1 entries
    std::vector<std::uint32_t> links;         ///< input pair indices, chain after chain
    std::vector<std::uint32_t> batchOffsets;  ///< batchCount() + 1 entries
    std::size_t chainCount() const { return vertexOffsets.empty() ? 0 : vertexOffsets.size() - 1; }
    std::size_t batchCount() const { return batchOffsets.empty() ? 0 : batchOffsets.size() - 1; }
    /// Index of chain k's first link in `links`.
    std::size_t linkOffset(std::size_t k) const { return vertexOffsets[k] - k; }
};

/// The least cosine a chain's next link makes with its last one, at rest: turns of at most
/// 60 degrees, so a chain follows a mesh's edge flow and never folds back; where a straight
/// continuation exists (a grid's rows, columns, diagonals) the most aligned link wins.
constexpr float kChainMinCosine = 0.5f;

/// Greedy chains, deterministic: batch after batch, each unused pair in index order whose two
/// vertices no chain of the batch holds yet starts a chain, which grows at both ends by the
/// unused pair most aligned with its end link (at rest; cosine >= minCosine, ties to the lower
/// pair index) whose far vertex is free in the batch. A rectangle cloth's edges become whole
/// straight rows, columns and diagonals, in four batches. pairs: (P, 2) vertex indices < vertexCount,
/// a != b; restPositions: (vertexCount) m. Throws ValueError on an index out of range or a pair
/// joining a vertex to itself.
ChainSet buildChains(const Edge* pairs, std::size_t pairCount, const Vec3f* restPositions, std::size_t vertexCount,
                     float minCosine = kChainMinCosine);

/// Scratch a chain solve needs: 6 doubles per link.
constexpr std::size_t kChainScratchPerLink = 6;

/// One XPBD iteration over a chain's m = n - 1 distance constraints together:
/// C_i = |x_{i+1} - x_i| - rest_i, n_i = (x_{i+1} - x_i) / |x_{i+1} - x_i|, solved for all i at
/// once as the linear system
///   (J W J^T + alpha~ I) dlambda = -C - alpha~ lambda,   alpha~ = compliance / h^2,
/// which is tridiagonal on a path: diagonal w_i + w_{i+1} + alpha~, off-diagonal
/// -w_{i+1} n_i . n_{i+1}; then x_i += w_i (n_{i-1} dlambda_{i-1} - n_i dlambda_i) and
/// lambda += dlambda. A one-link chain is distanceCorrection's projection (up to rounding). A
/// link with both ends pinned (and alpha~ = 0), or of zero or non-finite length, keeps
/// dlambda = 0 and couples to nothing. The matrix is symmetric positive semi-definite, so the
/// Thomas elimination needs no pivoting; where a pivot falls below 1e-6 of its diagonal (links
/// dependent: a run pulled taut and straight between two pinned vertices, whose linearised
/// solve would move the interior without bound) the links are projected one by one in chain
/// order instead (distanceCorrection). A chain only nearly that taut is still solved together,
/// and may move its interior by many times its violation.
///
/// vertex: (n) indices into x and w; x: positions, m, updated in place; w: inverse masses, 1/kg;
/// rest: (m) m; lambda: (m) N s^2, carried between iterations of one substep (start at 0);
/// compliance m/N, h s; scratch: (kChainScratchPerLink * m) doubles.
void chainDistanceSolve(const std::uint32_t* vertex, std::size_t n, Vec3f* x, const float* w, const float* rest,
                        float* lambda, float compliance, float h, double* scratch);

/// The strain limit of strainLimitCorrection on a chain's links together: the links with
/// C_i = |x_{i+1} - x_i| - (1 + maxStrain) rest_i > 0 (at entry) solved rigidly (alpha~ = 0) as
/// the tridiagonal system above restricted to them, the others left out; where that system is
/// ill conditioned, strainLimitCorrection link by link. maxStrain a fraction (0.08 = 8 %).
/// Arguments as chainDistanceSolve's.
void chainStrainLimitSolve(const std::uint32_t* vertex, std::size_t n, Vec3f* x, const float* w, const float* rest,
                           float maxStrain, double* scratch);

} // namespace sdfcloth
