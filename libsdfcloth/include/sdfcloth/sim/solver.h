// The sub-stepped XPBD solver: a model, the effects a scene built, and step().
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>

#include <memory>
#include <string>
#include <vector>

namespace sdfcloth {

struct SolverSettings {
    /// Substeps per step (Macklin et al. 2019 use one constraint iteration per substep).
    int substeps = 5;
};

class Solver {
public:
    /// Throws ValueError for substeps < 1 or a null effect.
    Solver(ClothModel model, std::vector<std::unique_ptr<Effect>> effects, const SolverSettings& settings = {});

    /// Advances `state` by dt seconds in settings.substeps substeps of dt / substeps.
    /// Throws ValueError for dt <= 0 or non-finite.
    void step(ClothState& state, float dt);

    const ClothModel& model() const { return mModel; }
    const std::vector<std::unique_ptr<Effect>>& effects() const { return mEffects; }
    const SolverSettings& settings() const { return mSettings; }
    /// The ordered effect list with parameters, one per line ("1. gravity: ...").
    std::string explain() const;

private:
    ClothModel mModel;
    std::vector<std::unique_ptr<Effect>> mEffects;
    // Per-phase lists (non-owning), so a substep touches only effects that take part.
    std::vector<Effect*> mForces, mConstraints, mVelocities;
    SolverSettings mSettings;
};

} // namespace sdfcloth
