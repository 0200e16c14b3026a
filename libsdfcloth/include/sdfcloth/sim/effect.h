// Effect: one self-contained piece of physics a scene can ask for (gravity, stretch, a
// collider, ...). The solver's step is the ordered list of the effects that were built; an
// effect not built costs nothing.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/errors.h>

#include <string>

namespace sdfcloth {

/// Substeps longer than this (s) get ceil(h / kMaxOneIterationSubstepS) iterations of the
/// Constraints phase instead of one; the 2 ms of 100 Hz x 5 substeps, or 8 ms of 25 Hz x 5, get one.
constexpr float kMaxOneIterationSubstepS = 0.01f;

/// What one substep tells the effects.
struct SubstepContext {
    float h = 0.f;      ///< substep length, s
    double time = 0.0;  ///< time at the end of this substep, s
    int substep = 0;    ///< index within the frame step, 0 .. substeps-1
    /// The Constraints phase's iteration, 0 .. iterations-1 (iterations is 1 unless the substep
    /// is longer than kMaxOneIterationSubstepS). XPBD effects reset their multipliers at 0.
    int iteration = 0;
    int iterations = 1;
};

/// The phases of a substep (Macklin et al. 2019, "Small Steps"), in order:
///  1. Forces:       v += h * a                       (gravity, wind, ...)
///  2. (solver)      xPrev = x; x += h * v
///  3. Constraints:  project x, one XPBD iteration     (stretch, bending, pins, contacts);
///                   a substep over kMaxOneIterationSubstepS repeats this phase (see there)
///  4. (solver)      v = (x - xPrev) / h
///  5. Velocities:   velocity-level corrections        (damping, friction, contact response)
/// An effect names the phases it joins; the solver calls nothing else.
class Effect {
public:
    enum Phase : unsigned { Forces = 1u, Constraints = 2u, Velocities = 4u };

    virtual ~Effect() = default;
    /// Short, stable name ("gravity", "stretch").
    virtual std::string name() const = 0;
    /// One line with every parameter and its unit, for `sdfcloth simulate --explain`.
    virtual std::string describe() const = 0;
    /// Bitwise OR of Phase values.
    virtual unsigned phases() const = 0;

    virtual void applyForces(const ClothModel&, ClothState&, const SubstepContext&) {}
    virtual void project(const ClothModel&, ClothState&, const SubstepContext&) {}
    virtual void solveVelocities(const ClothModel&, ClothState&, const SubstepContext&) {}

    /// What the effect keeps from one step to the next beyond the ClothState, as bytes, for
    /// checkpoints (run/checkpoint.h); empty (the default) for effects that keep nothing.
    /// Scratch rebuilt every substep is not state. Restoring it into an effect built from the
    /// same scene makes the following steps bitwise those of the uninterrupted run.
    virtual std::string saveState() const { return {}; }
    /// Takes what saveState() returned; FormatError for bytes it cannot take.
    virtual void restoreState(const std::string& state)
    {
        if (!state.empty()) throw FormatError(name() + ": this effect keeps no state, the checkpoint has some");
    }
};

} // namespace sdfcloth
