#include <sdfcloth/cloth/chains.h>
#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sdfcloth {

ChainSet buildChains(const Edge* pairs, std::size_t pairCount, const Vec3f* restPositions, std::size_t vertexCount,
                     float minCosine)
{
    // Pairs at each vertex (CSR), in pair order.
    std::vector<std::uint32_t> start(vertexCount + 1, 0), at(2 * pairCount);
    for (std::size_t p = 0; p < pairCount; ++p) {
        const Edge& e = pairs[p];
        if (e[0] >= vertexCount || e[1] >= vertexCount)
            throw ValueError("chains: pair " + std::to_string(p) + " is out of range (" + std::to_string(vertexCount) +
                             " vertices)");
        if (e[0] == e[1])
            throw ValueError("chains: pair " + std::to_string(p) + " joins vertex " + std::to_string(e[0]) +
                             " to itself");
        ++start[e[0] + 1];
        ++start[e[1] + 1];
    }
    for (std::size_t v = 0; v < vertexCount; ++v) start[v + 1] += start[v];
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t p = 0; p < pairCount; ++p) {
            at[fill[pairs[p][0]]++] = std::uint32_t(p);
            at[fill[pairs[p][1]]++] = std::uint32_t(p);
        }
    }
    auto unitAt = [&](std::uint32_t from, std::uint32_t to) {
        const Vec3f d = restPositions[to] - restPositions[from];
        const float len = length(d);
        return len > 0.f ? d * (1.f / len) : Vec3f{0.f, 0.f, 0.f};
    };

    ChainSet out;
    out.vertexOffsets.push_back(0);
    out.batchOffsets.push_back(0);
    out.vertices.reserve(pairCount + pairCount / 4 + 2);
    out.links.reserve(pairCount);
    std::vector<char> used(pairCount, 0);
    // The batch a vertex was last taken in (batches count from 1; 0: never).
    std::vector<std::uint32_t> takenIn(vertexCount, 0);
    std::vector<std::uint32_t> frontV, frontL; // the chain's growth before its seed, reversed
    std::size_t remaining = pairCount, firstUnused = 0;
    for (std::uint32_t batch = 1; remaining > 0; ++batch) {
        auto isFree = [&](std::uint32_t v) { return takenIn[v] != batch; };
        // Grows the chain from vertex `end`, whose last link points along `dir`, into `vs`/`ls`.
        auto grow = [&](std::uint32_t end, Vec3f dir, std::vector<std::uint32_t>& vs, std::vector<std::uint32_t>& ls) {
            for (;;) {
                std::uint32_t best = 0, bestTo = 0;
                float bestCos = minCosine;
                bool found = false;
                for (std::uint32_t i = start[end]; i < start[end + 1]; ++i) {
                    const std::uint32_t q = at[i];
                    if (used[q]) continue;
                    const std::uint32_t to = pairs[q][0] == end ? pairs[q][1] : pairs[q][0];
                    if (!isFree(to)) continue;
                    const float c = dot(unitAt(end, to), dir);
                    if (c > bestCos || (!found && c >= bestCos)) {
                        best = q;
                        bestTo = to;
                        bestCos = c;
                        found = true;
                    }
                }
                if (!found) return;
                used[best] = 1;
                --remaining;
                takenIn[bestTo] = batch;
                vs.push_back(bestTo);
                ls.push_back(best);
                dir = unitAt(end, bestTo);
                end = bestTo;
            }
        };
        while (firstUnused < pairCount && used[firstUnused]) ++firstUnused;
        for (std::size_t p = firstUnused; p < pairCount; ++p) {
            if (used[p]) continue;
            const std::uint32_t a = pairs[p][0], b = pairs[p][1];
            if (!isFree(a) || !isFree(b)) continue;
            used[p] = 1;
            --remaining;
            takenIn[a] = takenIn[b] = batch;
            frontV.clear();
            frontL.clear();
            grow(a, unitAt(b, a), frontV, frontL);
            for (std::size_t i = frontV.size(); i-- > 0;) out.vertices.push_back(frontV[i]);
            for (std::size_t i = frontL.size(); i-- > 0;) out.links.push_back(frontL[i]);
            out.vertices.push_back(a);
            out.vertices.push_back(b);
            out.links.push_back(std::uint32_t(p));
            grow(b, unitAt(a, b), out.vertices, out.links);
            out.vertexOffsets.push_back(std::uint32_t(out.vertices.size()));
        }
        out.batchOffsets.push_back(std::uint32_t(out.vertexOffsets.size() - 1));
    }
    return out;
}

namespace {

/// A pivot of the elimination below this fraction of its row's diagonal means the links are
/// (nearly) dependent: a taut run held straight between two pinned vertices, whose interior
/// uniform tension cannot move. The linearised solve there moves the interior without bound.
constexpr double kMinRelativePivot = 1e-6;

/// One solve of a chain's linearised links: row i is active when row(i, len_i, &rhs_i) says so
/// (rhs_i: the right-hand side -C_i - alpha~ lambda_i); an inactive row (and a link of zero
/// length, or with both ends pinned and alpha~ = 0) keeps dlambda_i = 0 and couples to nothing.
/// Writes dlambda into scratch + 5 m and moves x. Returns false, x untouched, where the solve
/// is not to be trusted: a pivot below kMinRelativePivot of its diagonal or a non-finite result.
template <class Row>
bool solveChain(const std::uint32_t* vertex, std::size_t n, Vec3f* x, const float* w, double at, double* scratch,
                Row&& row)
{
    const std::size_t m = n - 1;
    // scratch per link i: n_i (3; 0 for an inactive row), the eliminated super-diagonal c'_i,
    // the eliminated right-hand side d'_i, then dlambda_i.
    double* nrm = scratch;
    double* cp = scratch + 3 * m;
    double* dp = scratch + 4 * m;
    double* dl = scratch + 5 * m;
    double violation = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
        const Vec3f& p = x[vertex[i]];
        const Vec3f& q = x[vertex[i + 1]];
        const double dx = double(q[0]) - p[0], dy = double(q[1]) - p[1], dz = double(q[2]) - p[2];
        const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double wsum = double(w[vertex[i]]) + double(w[vertex[i + 1]]);
        double rhs = 0.0;
        if (len > 0.0 && std::isfinite(len) && wsum + at > 0.0 && row(i, len, &rhs)) {
            const double inv = 1.0 / len; // one division for the three components
            nrm[3 * i] = dx * inv;
            nrm[3 * i + 1] = dy * inv;
            nrm[3 * i + 2] = dz * inv;
            dp[i] = rhs;
            violation += std::fabs(rhs);
        } else {
            nrm[3 * i] = nrm[3 * i + 1] = nrm[3 * i + 2] = 0.0;
            dp[i] = 0.0;
        }
    }
    if (!std::isfinite(violation)) return false;
    if (!(violation > 0.0)) { // nothing to do
        for (std::size_t i = 0; i < m; ++i) dl[i] = 0.0;
        return true;
    }
    // Thomas elimination: row i has a_i = w_i + w_{i+1} + alpha~ (1 for an inactive row),
    // e_i = -w_{i+1} n_i . n_{i+1} to its right and e_{i-1} to its left. Its pivots
    // den_i = a_i - e_{i-1}^2 / den_{i-1} are ratios p_i / p_{i-1} of the continuants
    // p_i = a_i p_{i-1} - e_{i-1}^2 p_{i-2} (p_{-1} = 1, p_{-2} = 0): the recurrence carried from
    // row to row is two products and a difference, and each row's one division (1 / p_i) is off
    // it, so rows overlap in the pipeline instead of waiting for a division each. p is rescaled
    // by a power of two (exact) where it leaves [2^-500, 2^500]; ratios do not change.
    constexpr double kBig = 0x1p500, kSmall = 0x1p-500;
    double pPrev = 1.0, pPrev2 = 0.0, rPrev = 1.0; // p_{i-1}, p_{i-2}, 1 / p_{i-1}
    double prevD = 0.0, prevE = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
        const bool active = nrm[3 * i] != 0.0 || nrm[3 * i + 1] != 0.0 || nrm[3 * i + 2] != 0.0;
        const double a = active ? double(w[vertex[i]]) + double(w[vertex[i + 1]]) + at : 1.0;
        const double e = i + 1 < m ? -double(w[vertex[i + 1]]) * (nrm[3 * i] * nrm[3 * i + 3] +
                                                                  nrm[3 * i + 1] * nrm[3 * i + 4] +
                                                                  nrm[3 * i + 2] * nrm[3 * i + 5])
                                   : 0.0;
        double p = a * pPrev - (prevE * prevE) * pPrev2;
        double r = 1.0 / p;
        const double den = p * rPrev;         // p_i / p_{i-1}
        if (!(den > kMinRelativePivot * a) || !std::isfinite(den)) return false;
        const double invDen = pPrev * r;      // p_{i-1} / p_i
        cp[i] = e * invDen;
        dp[i] = (dp[i] - prevE * prevD) * invDen;
        prevD = dp[i];
        prevE = e;
        double q = pPrev;
        if (p > kBig) p *= kSmall, q *= kSmall, r *= kBig;
        else if (p < kSmall) p *= kBig, q *= kBig, r *= kSmall;
        pPrev2 = q;
        pPrev = p;
        rPrev = r;
    }
    dl[m - 1] = dp[m - 1];
    for (std::size_t i = m - 1; i-- > 0;) dl[i] = dp[i] - cp[i] * dl[i + 1];
    // With every n_i unit or 0 and every w finite, the moves are finite where dlambda is: checked
    // in full before any vertex moves.
    for (std::size_t i = 0; i < m; ++i)
        if (!std::isfinite(dl[i])) return false;
    // x_j += w_j (n_{j-1} dlambda_{j-1} - n_j dlambda_j).
    for (std::size_t j = 0; j < n; ++j) {
        const double wj = w[vertex[j]];
        if (!(wj > 0.0)) continue;
        double c[3] = {0.0, 0.0, 0.0};
        if (j > 0)
            for (int k = 0; k < 3; ++k) c[k] += nrm[3 * (j - 1) + k] * dl[j - 1];
        if (j < m)
            for (int k = 0; k < 3; ++k) c[k] -= nrm[3 * j + k] * dl[j];
        Vec3f& p = x[vertex[j]];
        p = Vec3f{float(double(p[0]) + wj * c[0]), float(double(p[1]) + wj * c[1]), float(double(p[2]) + wj * c[2])};
    }
    return true;
}

} // namespace

void chainDistanceSolve(const std::uint32_t* vertex, std::size_t n, Vec3f* x, const float* w, const float* rest,
                        float* lambda, float compliance, float h, double* scratch)
{
    if (n < 2) return;
    const double at = constraints_detail::alphaTilde(compliance, h);
    const bool solved = solveChain(vertex, n, x, w, at, scratch, [&](std::size_t i, double len, double* rhs) {
        *rhs = -(len - double(rest[i])) - at * double(lambda[i]);
        return std::isfinite(*rhs);
    });
    if (solved) {
        const double* dl = scratch + 5 * (n - 1);
        for (std::size_t i = 0; i + 1 < n; ++i) lambda[i] += float(dl[i]);
        return;
    }
    // Not solvable together: the links one by one, in chain order (Gauss-Seidel), which stays
    // bounded where the links are dependent.
    for (std::size_t i = 0; i + 1 < n; ++i) {
        const std::uint32_t a = vertex[i], b = vertex[i + 1];
        const Correction2 d = distanceCorrection(x[a], x[b], w[a], w[b], rest[i], compliance, h, lambda[i]);
        x[a] += d.dx0;
        x[b] += d.dx1;
    }
}

void chainStrainLimitSolve(const std::uint32_t* vertex, std::size_t n, Vec3f* x, const float* w, const float* rest,
                           float maxStrain, double* scratch)
{
    if (n < 2) return;
    const double stretchFactor = 1.0 + double(maxStrain);
    const bool solved = solveChain(vertex, n, x, w, 0.0, scratch, [&](std::size_t i, double len, double* rhs) {
        const double c = len - stretchFactor * double(rest[i]);
        *rhs = -c;
        return c > 0.0;
    });
    if (solved) return;
    for (std::size_t i = 0; i + 1 < n; ++i) {
        const std::uint32_t a = vertex[i], b = vertex[i + 1];
        Correction2 d;
        if (!strainLimitCorrection(x[a], x[b], w[a], w[b], rest[i], maxStrain, &d)) continue;
        x[a] += d.dx0;
        x[b] += d.dx1;
    }
}

} // namespace sdfcloth
