// Bending: one XPBD constraint per hinge (model.hinges), projected colour by colour like
// stretch (sim/stretch.h), so the result does not depend on the thread count.
#pragma once

#include <sdfcloth/cloth/coloring.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace sdfcloth {

enum class BendingModel {
    /// C = dihedral angle - rest angle (Mueller et al. 2007): any rest shape, flat or folded;
    /// compliance in rad^2/(N m), the inverse of a hinge's stiffness in N m/rad^2.
    Dihedral,
    /// C = 1/2 x^T Q x with Bergou et al. 2006's constant Q, treated as the constraint itself
    /// (dimensionless, >= 0): cheaper (no trigonometry) and pulls every hinge towards flat, so it
    /// is meant for cloth that is flat at rest. Compliance in 1/(N m).
    Isometric,
};

/// The bending effect: hinges (H, 4) from the model, per-hinge rest data from model.rest.
class BendingEffect : public Effect {
public:
    /// Throws ValueError for compliance < 0 or non-finite, or a hinge index out of range.
    BendingEffect(const ClothModel& model, float compliance, BendingModel kind);

    std::string name() const override { return "bending"; }
    /// e.g. "bending: dihedral, 800 hinges, compliance 0.01 rad^2/(N m), 9 colours".
    std::string describe() const override;
    unsigned phases() const override { return Constraints; }
    /// One sweep over the colours in order, each colour in parallel, writing into state.x.
    /// Throws ValueError when the state or model does not have this effect's vertex count.
    void project(const ClothModel& model, ClothState& state, const SubstepContext& ctx) override;

    BendingModel kind() const { return mKind; }
    float compliance() const { return mCompliance; }
    const std::vector<std::array<std::uint32_t, 4>>& hinges() const { return mHinges; }
    /// (H) radians, Dihedral only (empty otherwise).
    const std::vector<float>& restAngles() const { return mRestAngles; }
    const Coloring& coloring() const { return mColoring; }

private:
    BendingModel mKind;
    float mCompliance;
    std::size_t mVertexCount;
    std::vector<std::array<std::uint32_t, 4>> mHinges;
    std::vector<float> mRestAngles;          // Dihedral
    // The same, in colour order (mColoring.order), so a colour's sweep streams through memory.
    std::vector<std::array<std::uint32_t, 4>> mColoredHinges;
    std::vector<float> mColoredRestAngles;
    std::vector<std::array<float, 4>> mColoredK; // Isometric: isometricBendingFactor of each Q
    Coloring mColoring;
};

/// Bending over every hinge of the model; see BendingModel for C and the compliance unit.
std::unique_ptr<BendingEffect> makeBendingEffect(const ClothModel& model, float compliance,
                                                 BendingModel kind = BendingModel::Dihedral);

} // namespace sdfcloth
