#include <sdfcloth/cloth/constraints.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>

namespace sdfcloth {

BendingEffect::BendingEffect(const ClothModel& model, float compliance, BendingModel kind)
    : mKind(kind), mCompliance(compliance), mVertexCount(model.vertexCount()), mHinges(model.hinges)
{
    if (!std::isfinite(compliance) || compliance < 0.f)
        throw ValueError("bending: compliance must be finite and >= 0, got " + std::to_string(compliance));
    if (model.invMass.size() != mVertexCount)
        throw ValueError("bending: model has " + std::to_string(model.invMass.size()) + " inverse masses for " +
                         std::to_string(mVertexCount) + " vertices");
    // Range-checks every index before the rest data below reads positions.
    mColoring = colorConstraints(mHinges.empty() ? nullptr : mHinges.front().data(), mHinges.size(), 4, mVertexCount);
    const auto& p = model.rest.positions;
    std::vector<std::array<float, 10>> q; // Isometric: the hinges' Q, for their factors below
    if (kind == BendingModel::Dihedral) mRestAngles.reserve(mHinges.size());
    else q.reserve(mHinges.size());
    for (const auto& hg : mHinges) {
        const std::array<Vec3f, 4> x{p[hg[0]], p[hg[1]], p[hg[2]], p[hg[3]]};
        if (kind == BendingModel::Dihedral) mRestAngles.push_back(dihedralAngle(x));
        else q.push_back(isometricBendingQ(x));
    }
    mColoredHinges.reserve(mHinges.size());
    for (const std::uint32_t k : mColoring.order) {
        mColoredHinges.push_back(mHinges[k]);
        if (kind == BendingModel::Dihedral) mColoredRestAngles.push_back(mRestAngles[k]);
        else mColoredK.push_back(isometricBendingFactor(q[k]));
    }
}

std::string BendingEffect::describe() const
{
    char buf[160];
    std::snprintf(buf, sizeof buf, "bending: %s, %zu hinges, compliance %g %s, %zu colours",
                  mKind == BendingModel::Dihedral ? "dihedral" : "isometric", mHinges.size(), double(mCompliance),
                  mKind == BendingModel::Dihedral ? "rad^2/(N m)" : "1/(N m)", mColoring.colorCount());
    return buf;
}

void BendingEffect::project(const ClothModel& model, ClothState& state, const SubstepContext& ctx)
{
    if (state.x.size() != mVertexCount || model.invMass.size() != mVertexCount)
        throw ValueError("bending: built for " + std::to_string(mVertexCount) + " vertices, given a state of " +
                         std::to_string(state.x.size()) + " and a model of " +
                         std::to_string(model.invMass.size()));
    // Once per substep, as at short substeps, where the solver iterates the Constraints phase:
    // the bending corrections keep no multiplier, so repeating them would stiffen the cloth.
    if (ctx.iteration > 0) return;
    Vec3f* x = state.x.data();
    const float* w = model.invMass.data();
    const float alpha = mCompliance, h = ctx.h;
    const bool dihedral = mKind == BendingModel::Dihedral;
    for (std::size_t c = 0; c < mColoring.colorCount(); ++c) {
        // A colour's hinges share no vertex: each touches only its own four positions.
        tbb::parallel_for(tbb::blocked_range<std::size_t>(mColoring.offsets[c], mColoring.offsets[c + 1], 128),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i) {
                                  const auto& hg = mColoredHinges[i];
                                  const std::array<Vec3f, 4> xs{x[hg[0]], x[hg[1]], x[hg[2]], x[hg[3]]};
                                  const std::array<float, 4> ws{w[hg[0]], w[hg[1]], w[hg[2]], w[hg[3]]};
                                  const Correction4 d =
                                      dihedral ? dihedralBendingCorrection(xs, ws, mColoredRestAngles[i], alpha, h)
                                               : isometricBendingCorrection(xs, ws, mColoredK[i], alpha, h);
                                  for (int j = 0; j < 4; ++j) x[hg[j]] += d.dx[j];
                              }
                          });
    }
}

std::unique_ptr<BendingEffect> makeBendingEffect(const ClothModel& model, float compliance, BendingModel kind)
{
    return std::make_unique<BendingEffect>(model, compliance, kind);
}

} // namespace sdfcloth
