// Stretch, shear and bending effects on generated cloth: what they build, that projection
// relaxes towards the rest shape, XPBD's substep invariance (against plain PBD), and bitwise
// determinism across thread counts.
#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/util/errors.h>

#include "cloth/rectangle_grid.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>
#include <set>

using namespace sdfcloth;

namespace {

constexpr double kPi = 3.14159265358979323846;


void expectValidColoring(const Coloring& col, const std::vector<std::vector<std::uint32_t>>& verts)
{
    std::vector<int> seen(verts.size(), 0);
    for (std::size_t c = 0; c < col.colorCount(); ++c) {
        std::set<std::uint32_t> used;
        for (std::uint32_t i = col.offsets[c]; i < col.offsets[c + 1]; ++i) {
            ++seen[col.order[i]];
            for (std::uint32_t v : verts[col.order[i]]) EXPECT_TRUE(used.insert(v).second) << "colour " << c;
        }
    }
    for (int s : seen) EXPECT_EQ(s, 1);
}

double maxRelativeStretch(const DistanceEffect& e, const ClothState& s)
{
    double worst = 0;
    for (std::size_t k = 0; k < e.pairs().size(); ++k) {
        const double l = length(s.x[e.pairs()[k][0]] - s.x[e.pairs()[k][1]]);
        worst = std::max(worst, std::fabs(l - e.restLengths()[k]) / e.restLengths()[k]);
    }
    return worst;
}

/// Advances `state` by `seconds` in frames of 1/60 s, `substeps` each: gravity, predict, the
/// given projection, velocity update, then a substep-independent exponential damping so the
/// motion settles to the static equilibrium.
template <class Project>
void simulate(const ClothModel& model, ClothState& state, int substeps, double seconds, Project&& project)
{
    const float dt = 1.f / 60.f, h = dt / float(substeps);
    const Vec3f g{0.f, -9.81f, 0.f};
    const float damp = std::exp(-4.f * h);
    const int frames = int(std::lround(seconds / dt));
    for (int f = 0; f < frames; ++f)
        for (int s = 0; s < substeps; ++s) {
            for (std::size_t i = 0; i < state.x.size(); ++i) {
                if (model.invMass[i] > 0.f) state.v[i] += g * h;
                state.xPrev[i] = state.x[i];
                state.x[i] += state.v[i] * h;
            }
            project(state, SubstepContext{h, state.time + h, s});
            for (std::size_t i = 0; i < state.x.size(); ++i)
                state.v[i] = (state.x[i] - state.xPrev[i]) * (damp / h);
            state.time += h;
        }
}

/// A vertical chain of `links` links of `linkLength` m, particles of `mass` kg, the top one
/// pinned.
ClothModel chain(int links, float linkLength, float mass)
{
    ClothModel m;
    for (int i = 0; i <= links; ++i) m.rest.positions.push_back({0.f, -linkLength * float(i), 0.f});
    m.mass.assign(std::size_t(links) + 1, mass);
    m.invMass.assign(std::size_t(links) + 1, 1.f / mass);
    m.invMass[0] = 0.f;
    for (int i = 0; i < links; ++i) m.edges.push_back({std::uint32_t(i), std::uint32_t(i + 1)});
    return m;
}

struct ChainResult {
    double statics;      ///< m, alpha m g (1 + 2 + ... + N): link k carries the weight below it
    double xpbd[3];      ///< m, settled elongation at 5 / 10 / 20 substeps
    double pbd[3];       ///< m, the same with plain PBD (stiffness 0.5 per iteration)
};

/// Settles a hanging chain for 4 s at 5, 10 and 20 substeps of a 1/60 s frame, XPBD (the
/// DistanceEffect) and plain PBD: the rigid projection scaled by a per-iteration stiffness,
/// which has no notion of time, so its effective stiffness changes with the substep.
ChainResult hangingChain(int links, float linkLength, float mass, float alpha,
                         DistanceSolver solver = DistanceSolver::GaussSeidel)
{
    const ClothModel m = chain(links, linkLength, mass);
    ChainResult out;
    out.statics = double(alpha) * mass * 9.81 * links * (links + 1) / 2.0;
    const std::vector<float> rest(std::size_t(links), linkLength);
    const int counts[3] = {5, 10, 20};
    for (int i = 0; i < 3; ++i) {
        DistanceEffect e(m, m.edges, rest, alpha, "stretch", "links", 1, solver);
        ClothState s = makeRestState(m);
        simulate(m, s, counts[i], 4.0, [&](ClothState& st, const SubstepContext& c) { e.project(m, st, c); });
        out.xpbd[i] = -s.x.back().y - double(linkLength) * links;
        ClothState p = makeRestState(m);
        simulate(m, p, counts[i], 4.0, [&](ClothState& st, const SubstepContext& c) {
            for (int k = 0; k < links; ++k) {
                const Correction2 d = distanceCorrection(st.x[k], st.x[k + 1], m.invMass[k], m.invMass[k + 1],
                                                         linkLength, 0.f, c.h);
                st.x[k] += d.dx0 * 0.5f;
                st.x[k + 1] += d.dx1 * 0.5f;
            }
        });
        out.pbd[i] = -p.x.back().y - double(linkLength) * links;
    }
    std::printf("chain %d x %g m, %g kg, alpha %g m/N: statics %.3f mm; XPBD %.3f / %.3f / %.3f mm; "
                "PBD(k=0.5) %.3f / %.3f / %.3f mm at 5 / 10 / 20 substeps\n",
                links, double(linkLength), double(mass), double(alpha), out.statics * 1e3, out.xpbd[0] * 1e3,
                out.xpbd[1] * 1e3, out.xpbd[2] * 1e3, out.pbd[0] * 1e3, out.pbd[1] * 1e3, out.pbd[2] * 1e3);
    return out;
}

} // namespace

TEST(Stretch, OneConstraintPerEdgeWithFewColoursOrChains)
{
    const ClothModel m = test::rectangleGrid(21, 21);
    const auto e = makeStretchEffect(m, 0.f, 1, DistanceSolver::GaussSeidel);
    ASSERT_EQ(e->pairs().size(), m.edges.size());
    EXPECT_EQ(e->name(), "stretch");
    EXPECT_EQ(e->phases(), unsigned(Effect::Constraints));
    for (std::size_t k = 0; k < m.edges.size(); ++k)
        EXPECT_FLOAT_EQ(e->restLengths()[k],
                        length(m.rest.positions[m.edges[k][0]] - m.rest.positions[m.edges[k][1]]));
    std::vector<std::vector<std::uint32_t>> verts;
    for (const Edge& p : e->pairs()) verts.push_back({p[0], p[1]});
    expectValidColoring(e->coloring(), verts);
    EXPECT_LE(e->coloring().colorCount(), 12u);
    const std::string expected = "stretch: " + std::to_string(m.edges.size()) + " edges, compliance 0 m/N, " +
                                 std::to_string(e->coloring().colorCount()) + " colours";
    EXPECT_EQ(e->describe(), expected);
    std::printf("%s\n", e->describe().c_str());
    // By chains (the default): the same pairs, no colouring, a grid's rows, columns and diagonals.
    const auto c = makeStretchEffect(m, 0.f);
    EXPECT_EQ(c->solver(), DistanceSolver::Chains);
    EXPECT_EQ(c->pairs(), e->pairs());
    EXPECT_EQ(c->coloring().colorCount(), 0u);
    EXPECT_EQ(c->chains().links.size(), m.edges.size());
    EXPECT_EQ(c->describe(), "stretch: " + std::to_string(m.edges.size()) + " edges, compliance 0 m/N, " +
                                 std::to_string(c->chains().chainCount()) + " chains in " +
                                 std::to_string(c->chains().batchCount()) + " batches");
    std::printf("%s\n", c->describe().c_str());
    EXPECT_THROW(makeStretchEffect(m, -1.f), ValueError);
    EXPECT_THROW(makeStretchEffect(m, NAN), ValueError);
}

TEST(Shear, AddsTheOtherDiagonalOfEveryQuad)
{
    const int rows = 9, cols = 13;
    const ClothModel m = test::rectangleGrid(rows, cols, 1.2f, 0.8f);
    const auto e = makeShearEffect(m, 1e-4f);
    ASSERT_EQ(e->pairs().size(), std::size_t((rows - 1) * (cols - 1)));
    EXPECT_EQ(e->name(), "shear");
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges, quads;
    for (const Edge& ed : m.edges) edges.insert({ed[0], ed[1]});
    const double diag = std::hypot(1.2 / (cols - 1), 0.8 / (rows - 1));
    for (std::size_t k = 0; k < e->pairs().size(); ++k) {
        const Edge p = e->pairs()[k];
        EXPECT_EQ(edges.count({p[0], p[1]}), 0u) << "diagonal " << k << " is already an edge";
        const int r0 = int(p[0]) / cols, c0 = int(p[0]) % cols, r1 = int(p[1]) / cols, c1 = int(p[1]) % cols;
        EXPECT_EQ(std::abs(r1 - r0), 1);
        EXPECT_EQ(std::abs(c1 - c0), 1);
        EXPECT_TRUE(quads.insert({std::min(r0, r1), std::min(c0, c1)}).second) << "quad with two shear pairs";
        EXPECT_NEAR(e->restLengths()[k], diag, 1e-6);
    }
    std::printf("%s\n", e->describe().c_str());
    ClothModel noGrid = m;
    noGrid.gridRows = noGrid.gridColumns = 0;
    EXPECT_THROW(makeShearEffect(noGrid, 0.f), ValueError);
    noGrid.gridRows = rows + 1;
    noGrid.gridColumns = cols;
    EXPECT_THROW(makeShearEffect(noGrid, 0.f), ValueError);
}

TEST(Stretch, StretchedRectangleRelaxesToRestLengths)
{
    const ClothModel m = test::rectangleGrid(25, 25);
    const auto stretch = makeStretchEffect(m, 0.f);
    const auto shear = makeShearEffect(m, 0.f);
    ClothState s = makeRestState(m);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(-0.005f, 0.005f);
    for (Vec3f& p : s.x) p = Vec3f{1.3f * p.x, p.y, 1.2f * p.z} + Vec3f{u(rng), u(rng), u(rng)};
    const double initial = maxRelativeStretch(*stretch, s);
    ASSERT_GT(initial, 0.15);
    double previous = initial;
    for (int it = 0; it < 400; ++it) {
        stretch->project(m, s, {1.f / 300.f, 0.0, 0});
        shear->project(m, s, {1.f / 300.f, 0.0, 0});
        if (it % 100 == 99) {
            const double now = maxRelativeStretch(*stretch, s);
            EXPECT_LT(now, previous) << "iteration " << it;
            previous = now;
        }
    }
    for (const Vec3f& p : s.x) ASSERT_TRUE(isFinite(p));
    std::printf("max relative stretch %.4f -> %.2e after 400 sweeps\n", initial, previous);
    EXPECT_LT(previous, 1e-3);
}

TEST(Stretch, IterationsAreThatManySweepsInOneProjection)
{
    // k sweeps in one projection are k single sweeps in a row (rigid: no multiplier to carry),
    // to the bit; and they leave less stretch than one.
    const ClothModel m = test::rectangleGrid(25, 25);
    const auto one = makeStretchEffect(m, 0.f), four = makeStretchEffect(m, 0.f, 4);
    EXPECT_EQ(four->iterations(), 4);
    EXPECT_NE(four->describe().find("4 iterations"), std::string::npos) << four->describe();
    ClothState a = makeRestState(m);
    for (Vec3f& p : a.x) p = Vec3f{1.3f * p.x, p.y, 1.2f * p.z};
    ClothState b = a;
    for (int k = 0; k < 4; ++k) one->project(m, a, {1.f / 300.f, 0.0, 0});
    four->project(m, b, {1.f / 300.f, 0.0, 0});
    ASSERT_EQ(a.x.size(), b.x.size());
    EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3f)), 0);
    ClothState c = makeRestState(m);
    for (Vec3f& p : c.x) p = Vec3f{1.3f * p.x, p.y, 1.2f * p.z};
    one->project(m, c, {1.f / 300.f, 0.0, 0});
    EXPECT_LT(maxRelativeStretch(*four, b), maxRelativeStretch(*one, c));
    EXPECT_THROW(makeStretchEffect(m, 0.f, 0), ValueError);
    EXPECT_THROW(makeShearEffect(m, 0.f, 0), ValueError);
}

TEST(Stretch, XpbdHangingChainIsSubstepInvariantWhenComplianceDominates)
{
    // One XPBD iteration per substep leaves a Gauss-Seidel residual of relative size about
    // w h^2 / alpha (inverse mass times substep^2 over compliance). Where the compliance term
    // alpha / h^2 dominates w, the settled elongation is the statics' at any substep count.
    const ChainResult r = hangingChain(5, 0.2f, 0.1f, 0.02f); // w h^2 / alpha ~ 5e-3 at 5 substeps
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(r.xpbd[i], r.xpbd[2], 0.02 * r.xpbd[2]) << i;
        EXPECT_NEAR(r.xpbd[i], r.statics, 0.02 * r.statics) << i;
    }
    // PBD on the same chain: its sag goes with h^2.
    EXPECT_GT(r.pbd[0], 2.0 * r.pbd[2]);
    EXPECT_GT(std::fabs(r.pbd[0] - r.pbd[1]), 0.1 * r.pbd[1]);
}

TEST(Stretch, XpbdStiffChainConvergesToStaticsPbdDoesNot)
{
    // Stiff relative to the particle mass (w h^2 / alpha ~ 1 at 5 substeps): one iteration per
    // substep does not resolve the constraint, so the sag is too large, but the excess over the
    // statics shrinks with h^2 (Macklin et al. 2019): XPBD converges to the right elongation as
    // the substeps grow. PBD converges to a rigid chain instead, whatever its stiffness says.
    const ChainResult r = hangingChain(10, 0.1f, 0.01f, 1e-3f);
    const double e5 = r.xpbd[0] - r.statics, e10 = r.xpbd[1] - r.statics, e20 = r.xpbd[2] - r.statics;
    EXPECT_GT(e5, 0.0);
    EXPECT_GT(e5 / e10, 3.0); // ~4 for O(h^2)
    EXPECT_GT(e10 / e20, 3.0);
    EXPECT_LT(e20, 0.1 * r.statics);
    EXPECT_GT(r.pbd[0] / r.pbd[1], 3.0);
    EXPECT_GT(r.pbd[1] / r.pbd[2], 3.0);
    EXPECT_LT(r.pbd[2], 0.25 * r.statics);
}

TEST(Stretch, ChainsSolveAStiffChainToItsStaticsAtAnySubstepCount)
{
    // The chain above, where one Gauss-Seidel sweep per substep leaves the sag too large: the
    // chain solve is the substep's linearised system solved exactly (implicit Euler on a
    // straight chain), so it settles at the statics at 5 substeps already.
    const ChainResult r = hangingChain(10, 0.1f, 0.01f, 1e-3f, DistanceSolver::Chains);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.xpbd[i], r.statics, 0.01 * r.statics) << i;
}

TEST(Stretch, ChainsHoldAHangingClothThatSinglePairSweepsLetSag)
{
    // A vertical 41 x 41, 0.8 m cloth hanging from its top row, inextensible stretch and shear,
    // 4 sweeps per substep at 5 substeps of a 1/60 s frame: Gauss-Seidel over single edges
    // moves a correction a few edges per sweep, so the 40 rows below the pins stretch; a chain
    // sweep carries it down each whole column.
    RectangleSettings r;
    r.rows = 41;
    r.columns = 41;
    r.width = 0.8f;
    r.height = 0.8f;
    r.center = {0.f, 0.f, 0.f};
    r.uAxis = {1.f, 0.f, 0.f};
    r.vAxis = {0.f, -1.f, 0.f}; // row 0 at the top
    ClothModel m = makeRectangleModel(r, 0.1f);
    for (int c = 0; c < r.columns; ++c) m.invMass[std::size_t(c)] = 0.f;
    double strain[2];
    const DistanceSolver solvers[2] = {DistanceSolver::GaussSeidel, DistanceSolver::Chains};
    for (int i = 0; i < 2; ++i) {
        const auto stretch = makeStretchEffect(m, 0.f, 4, solvers[i]);
        const auto shear = makeShearEffect(m, 0.f, 4, solvers[i]);
        ClothState s = makeRestState(m);
        simulate(m, s, 5, 2.0, [&](ClothState& st, const SubstepContext& c) {
            stretch->project(m, st, c);
            shear->project(m, st, c);
        });
        for (const Vec3f& p : s.x) ASSERT_TRUE(isFinite(p));
        strain[i] = maxRelativeStretch(*stretch, s);
    }
    std::printf("hanging 41 x 41 cloth, 5 substeps: largest strain %.4f (gauss-seidel) vs %.4f (chains)\n", strain[0],
                strain[1]);
    EXPECT_LT(strain[1], 0.01);
    EXPECT_GT(strain[0], 3.0 * strain[1]);
}

TEST(Stretch, XpbdHangingClothStripIsSubstepInvariant)
{
    // A vertical 0.2 m x 1 m strip of 0.25 m quads, top row pinned, stretch + shear with one
    // compliance, in the regime where the compliance dominates (w h^2 / alpha ~ 1e-3).
    RectangleSettings r;
    r.rows = 5;
    r.columns = 3;
    r.width = 0.2f;
    r.height = 1.f;
    r.center = {0.f, 0.f, 0.f};
    r.uAxis = {1.f, 0.f, 0.f};
    r.vAxis = {0.f, -1.f, 0.f}; // row 0 at the top (y = +0.5)
    ClothModel m = makeRectangleModel(r, 0.5f);
    for (int c = 0; c < r.columns; ++c) m.invMass[std::size_t(c)] = 0.f;
    const float alpha = 1.f;
    const auto stretch = makeStretchEffect(m, alpha);
    const auto shear = makeShearEffect(m, alpha);
    double elongation[3];
    const int counts[3] = {5, 10, 20};
    for (int i = 0; i < 3; ++i) {
        ClothState s = makeRestState(m);
        simulate(m, s, counts[i], 4.0, [&](ClothState& st, const SubstepContext& c) {
            stretch->project(m, st, c);
            shear->project(m, st, c);
        });
        double bottom = 0;
        for (int c = 0; c < r.columns; ++c) bottom += s.x[std::size_t((r.rows - 1) * r.columns + c)].y;
        elongation[i] = (-0.5 - bottom / r.columns) / 1.0; // strain of the strip
    }
    std::printf("strip strain %.5f / %.5f / %.5f at 5 / 10 / 20 substeps\n", elongation[0], elongation[1],
                elongation[2]);
    ASSERT_GT(elongation[2], 1e-3);
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(elongation[i], elongation[2], 0.02 * elongation[2]);
}

TEST(Bending, BuildsOnePerHingeWithRestData)
{
    const ClothModel m = test::rectangleGrid(15, 15);
    const auto d = makeBendingEffect(m, 0.f, BendingModel::Dihedral);
    const auto q = makeBendingEffect(m, 1e-2f, BendingModel::Isometric);
    ASSERT_EQ(d->hinges().size(), m.hinges.size());
    ASSERT_EQ(d->restAngles().size(), m.hinges.size());
    for (float a : d->restAngles()) EXPECT_NEAR(a, kPi, 1e-5); // flat rest
    EXPECT_EQ(d->name(), "bending");
    std::vector<std::vector<std::uint32_t>> verts;
    for (const auto& h : m.hinges) verts.push_back({h[0], h[1], h[2], h[3]});
    expectValidColoring(d->coloring(), verts);
    std::printf("%s\n%s\n", d->describe().c_str(), q->describe().c_str());
    EXPECT_NE(d->describe().find(std::to_string(m.hinges.size()) + " hinges"), std::string::npos);
    EXPECT_THROW(makeBendingEffect(m, -1.f, BendingModel::Dihedral), ValueError);
}

TEST(Bending, WrinkledClothFlattensAndKeepsMomentum)
{
    const ClothModel m = test::rectangleGrid(20, 20);
    for (BendingModel kind : {BendingModel::Dihedral, BendingModel::Isometric}) {
        const auto b = makeBendingEffect(m, 0.f, kind);
        ClothState s = makeRestState(m);
        std::mt19937 rng(4);
        std::uniform_real_distribution<float> u(-0.01f, 0.01f);
        for (Vec3f& p : s.x) p.y += u(rng);
        auto bend = [&]() {
            double sum = 0;
            for (const auto& h : m.hinges)
                sum += kPi - dihedralAngle({s.x[h[0]], s.x[h[1]], s.x[h[2]], s.x[h[3]]});
            return sum / double(m.hinges.size());
        };
        const double before = bend();
        const std::vector<Vec3f> x0 = s.x;
        b->project(m, s, {0.01f, 0.0, 0});
        double px = 0, py = 0, pz = 0; // linear momentum change, sum m dx
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            const Vec3f d = s.x[i] - x0[i];
            px += m.mass[i] * d.x;
            py += m.mass[i] * d.y;
            pz += m.mass[i] * d.z;
        }
        EXPECT_LT(std::sqrt(px * px + py * py + pz * pz), 1e-7);
        for (int it = 0; it < 100; ++it) b->project(m, s, {0.01f, 0.0, 0});
        const double after = bend();
        std::printf("%s: mean bend angle %.4f -> %.5f rad after 101 sweeps\n",
                    kind == BendingModel::Dihedral ? "dihedral" : "isometric", before, after);
        EXPECT_LT(after, 0.2 * before);
    }
}

/// The largest edge strain |x_a - x_b| / rest - 1 (stretch only; compression is not limited).
double maxEdgeStrain(const ClothModel& m, const ClothState& s)
{
    double worst = -1;
    for (const Edge& e : m.edges) {
        const double rest = length(m.rest.positions[e[0]] - m.rest.positions[e[1]]);
        worst = std::max(worst, length(s.x[e[0]] - s.x[e[1]]) / rest - 1.0);
    }
    return worst;
}

TEST(StrainLimit, CapsEveryEdgeAndTouchesNoEdgeWithinIt)
{
    const ClothModel m = test::rectangleGrid(25, 25);
    StrainLimitEffect limit(m, 0.08f);
    EXPECT_EQ(limit.name(), "strain_limit");
    EXPECT_EQ(limit.phases(), unsigned(Effect::Constraints | Effect::Velocities));
    EXPECT_NE(limit.describe().find(std::to_string(m.edges.size()) + " edges at most 8 % longer"), std::string::npos)
        << limit.describe();
    const SubstepContext ctx{1.f / 300.f, 0.0, 0};
    // Within the limit everywhere (5 %): not a bit changes.
    ClothState s = makeRestState(m);
    for (Vec3f& p : s.x) p = Vec3f{1.05f * p.x, p.y, 1.05f * p.z};
    const std::vector<Vec3f> before = s.x;
    limit.project(m, s, ctx);
    EXPECT_EQ(std::memcmp(before.data(), s.x.data(), before.size() * sizeof(Vec3f)), 0);
    // One vertex pulled out of the resting cloth by 30 % of an edge: back within the limit
    // (to round-off) after a few projections, and never longer than it started.
    ClothState one = makeRestState(m);
    const std::uint32_t v = 12 * 25 + 12;
    one.x[v].y += 0.3f * length(m.rest.positions[v] - m.rest.positions[v + 1]) * 3.f;
    const double initial = maxEdgeStrain(m, one);
    ASSERT_GT(initial, 0.3);
    std::printf("one vertex out: max strain %.3f", initial);
    for (int k = 1; k <= 8; ++k) {
        limit.project(m, one, ctx);
        const double now = maxEdgeStrain(m, one);
        std::printf(" -> %.4f", now);
        EXPECT_LE(now, initial) << "projection " << k;
    }
    std::printf("\n");
    EXPECT_LT(maxEdgeStrain(m, one), 0.08 + 1e-4);
    // The whole cloth stretched 30 %: Gauss-Seidel carries the cap across the cloth in many sweeps.
    ClothState all = makeRestState(m);
    for (Vec3f& p : all.x) p = Vec3f{1.3f * p.x, p.y, 1.3f * p.z};
    for (int k = 0; k < 1000; ++k) limit.project(m, all, ctx);
    EXPECT_LT(maxEdgeStrain(m, all), 0.08 + 1e-3);
    // In the Velocities phase (after what the colliders' velocity passes move) the same
    // limit, with the velocities changed by the positions' change over h; within the limit,
    // not a bit of either changes.
    ClothState late = makeRestState(m);
    late.x[v].y += 0.3f * length(m.rest.positions[v] - m.rest.positions[v + 1]) * 3.f;
    for (Vec3f& u : late.v) u = Vec3f{0.f, -1.f, 0.f};
    const ClothState start = late;
    ClothState projected = late;
    limit.project(m, projected, ctx);
    limit.solveVelocities(m, late, ctx);
    const float invH = 1.f / ctx.h;
    bool moved = false;
    for (std::size_t i = 0; i < late.x.size(); ++i) {
        EXPECT_EQ(late.x[i], projected.x[i]) << i;
        EXPECT_EQ(late.v[i], start.v[i] + (late.x[i] - start.x[i]) * invH) << i;
        moved = moved || late.x[i] != start.x[i];
    }
    EXPECT_TRUE(moved);
    ClothState within = makeRestState(m);
    for (Vec3f& p : within.x) p = Vec3f{1.05f * p.x, p.y, 1.05f * p.z};
    for (Vec3f& u : within.v) u = Vec3f{0.3f, -1.f, 0.2f};
    const ClothState untouched = within;
    limit.solveVelocities(m, within, ctx);
    EXPECT_EQ(std::memcmp(untouched.x.data(), within.x.data(), within.x.size() * sizeof(Vec3f)), 0);
    EXPECT_EQ(std::memcmp(untouched.v.data(), within.v.data(), within.v.size() * sizeof(Vec3f)), 0);
    EXPECT_THROW(StrainLimitEffect(m, 0.f), ValueError);
    EXPECT_THROW(StrainLimitEffect(m, -0.1f), ValueError);
    EXPECT_THROW(StrainLimitEffect(m, NAN), ValueError);
}

TEST(StrainLimit, PinnedVerticesStay)
{
    ClothModel m = test::rectangleGrid(9, 9);
    m.invMass[0] = 0.f;
    m.invMass[8] = 0.f;
    ClothState s = makeRestState(m);
    s.x[40].y -= 0.05f; // the middle pulled down
    const Vec3f pinned0 = s.x[0], pinned8 = s.x[8];
    StrainLimitEffect limit(m, 0.05f);
    for (int k = 0; k < 50; ++k) limit.project(m, s, {1.f / 300.f, 0.0, 0});
    EXPECT_EQ(s.x[0], pinned0);
    EXPECT_EQ(s.x[8], pinned8);
    EXPECT_LT(maxEdgeStrain(m, s), 0.05 + 1e-4);
}

TEST(Effects, ProjectionIsBitwiseIdenticalAtOneAndTwoThreads)
{
    const ClothModel m = test::rectangleGrid(64, 64);
    std::vector<std::unique_ptr<Effect>> effects;
    effects.push_back(makeStretchEffect(m, 1e-5f));
    effects.push_back(makeShearEffect(m, 1e-4f));
    effects.push_back(makeBendingEffect(m, 1e-3f, BendingModel::Dihedral));
    effects.push_back(makeBendingEffect(m, 1e-3f, BendingModel::Isometric));
    effects.push_back(std::make_unique<StrainLimitEffect>(m, 0.001f));
    effects.push_back(makeStretchEffect(m, 1e-5f, 2, DistanceSolver::Chains));
    effects.push_back(makeShearEffect(m, 1e-4f, 2, DistanceSolver::Chains));
    effects.push_back(std::make_unique<StrainLimitEffect>(m, 0.001f, DistanceSolver::Chains));
    ClothState start = makeRestState(m);
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> u(-0.004f, 0.004f);
    for (Vec3f& p : start.x) p += Vec3f{u(rng), u(rng), u(rng)};
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        ClothState s = start;
        for (int it = 0; it < 5; ++it)
            for (auto& e : effects) e->project(m, s, {1.f / 300.f, 0.0, 0});
        return s.x;
    };
    const std::vector<Vec3f> one = run(1), two = run(2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(Vec3f)), 0);
    EXPECT_NE(std::memcmp(one.data(), start.x.data(), one.size() * sizeof(Vec3f)), 0);
}

TEST(Effects, RejectMismatchedStates)
{
    const ClothModel m = test::rectangleGrid(5, 5);
    const auto e = makeStretchEffect(m, 0.f);
    ClothState s = makeRestState(m);
    s.x.pop_back();
    EXPECT_THROW(e->project(m, s, {0.01f, 0.0, 0}), ValueError);
    EXPECT_THROW(StrainLimitEffect(m, 0.1f).project(m, s, {0.01f, 0.0, 0}), ValueError);
    EXPECT_THROW(DistanceEffect(m, {{0, 0}}, {1.f}, 0.f), ValueError);
    EXPECT_THROW(DistanceEffect(m, {{0, 1}}, {}, 0.f), ValueError);
    EXPECT_THROW(DistanceEffect(m, {{0, 99}}, {1.f}, 0.f), ValueError);
}
