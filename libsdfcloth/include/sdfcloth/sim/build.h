// From a scene description to a running simulation: builds the model and exactly the effects
// the scene names, nothing else (no collider named: no grid is read).
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/solver.h>

#include <memory>

namespace sdfcloth {

/// A solver built from a scene plus its initial state.
struct Simulation {
    std::unique_ptr<Solver> solver;
    ClothState state;
    float frameDt = 0.01f; ///< s, one frame step (scene.frameDtS())
};

/// Builds the cloth (rectangle or mesh file), then the effects in a fixed order: gravity,
/// wind, stretch, shear, bending, pins, kinematic pins, colliders (each in file order),
/// damping. Throws the library's typed errors (a .vdb that is not a level set, vertex indices
/// out of range for a mesh cloth, ...), messages naming the scene's key path where they can.
Simulation buildSimulation(const SceneDesc& scene);

} // namespace sdfcloth
