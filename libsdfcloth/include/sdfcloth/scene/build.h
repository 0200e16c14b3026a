// From a scene description to a running simulation: builds the model and exactly the effects
// the scene names, nothing else (no collider named: no grid is read).
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/solver.h>

#include <memory>
#include <vector>

namespace sdfcloth {

/// A solver built from a scene plus its initial state.
struct Simulation {
    std::unique_ptr<Solver> solver;
    ClothState state;
    float frameDt = 0.01f; ///< s, one frame step (scene.frameDtS())
    /// The solver's colliders, one per effects.colliders[i], in scene order. Non-owning: the
    /// solver owns them, so they live as long as `solver` (moving a Simulation keeps them valid).
    /// For tools and metrics: sdf(), transformAt(t), settings(), stats(); for a host driving
    /// them, appendMotionKey (run/run.h: Run::setColliderPose).
    std::vector<ColliderEffect*> colliders;
};

/// The Sdf of effects.colliders[index] as buildSimulation builds it (an analytic shape, or the
/// .vdb file read and wrapped in a VdbSdf with the collider's interpolation), in the
/// collider's own frame. Throws as buildSimulation does; ValueError for an index out of range.
SdfPtr buildColliderSdf(const SceneDesc& scene, std::size_t index);

/// `grid` as vdb collider effects.colliders[index] would read it from its file: checked as a
/// level set that means what it says (the load's ValueErrors, naming `source`: a file, or
/// where a host's grid came from), read with the collider's interpolation, read path and far
/// field, its band widened to the collider's shell. ValueError for an index out of range, a
/// collider that is not a vdb one, or a null grid.
SdfPtr buildColliderGridSdf(const SceneDesc& scene, std::size_t index, const openvdb::FloatGrid::Ptr& grid,
                            const std::string& source);

/// Builds the cloth (rectangle or mesh file), then the effects in a fixed order: gravity,
/// wind, stretch, shear, bending, pins, kinematic pins (each in file order), tethers
/// (buildsTethers), colliders (in file order), the strain limit, damping. Each collider gets
/// its desc's settings, its label (the shape's name or the .vdb file name) and its motion, and
/// is listed in Simulation::colliders. Throws the library's
/// typed errors (a .vdb that is not a level set, vertex indices out of range for a mesh cloth,
/// ...), messages naming the scene's key path where they can.
Simulation buildSimulation(const SceneDesc& scene);

/// The meter a scene's metrics.jitter block asks for, on `sim` built from that scene (the
/// collider sim.colliders[collider], the traced vertex, the window start and contact distance);
/// nullptr when the scene has no such block. Throws ValueError, naming the key path, for a
/// collider or vertex the simulation does not have.
std::unique_ptr<JitterMeter> makeJitterMeter(const SceneDesc& scene, const Simulation& sim);

} // namespace sdfcloth
