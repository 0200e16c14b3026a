// Run: one scene's simulation advanced frame by frame, the step every driver takes (`sdfcloth
// simulate`, Python's Simulation, the robustness runner, the accuracy bench): the solver's
// frame step, timed, then that frame's metrics and the scene's jitter meter. What a driver
// does with a frame (write it, check it against bounds) stays with the driver.
#pragma once

#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/metrics.h>

#include <memory>
#include <string>

namespace sdfcloth {

class Run {
public:
    /// Builds `scene` (buildSimulation, makeJitterMeter: their errors) and measures frame 0:
    /// its metrics (contact fields zero: nothing was detected yet) and the jitter meter's first
    /// observation. ValueError when the scene builds no solver.
    explicit Run(SceneDesc scene);

    /// Steps one frame (the scene's frame time in its substeps), then measures it: metrics
    /// (stepSeconds: the wall-clock time of the solver step alone) and the jitter meter's
    /// observation. Returns last(). Non-finite positions do not throw here: see
    /// throwIfNotFinite.
    const FrameMetrics& step();

    /// Drives collider `index` (scene order) from the host, frame by frame: it stands at the
    /// pose (translate [m]; Euler angles about x, then y, then z [degrees], as a scene key's
    /// "translate" and "rotate_deg") at the end of the next step(), moving there as its track
    /// interpolates keys (ColliderSettings::motion: the scene's "motion" settings, or linear
    /// with slerp for a collider the scene does not move). Its track gains a key at the end
    /// of the next frame, and first one at the current time holding the pose it stands at
    /// (its last key's, or the rest pose) when its last key is earlier. The same poses
    /// written as the scene's keys, one per frame at the frame times, give the same frames,
    /// bit for bit, with linear keys. With Catmull-Rom keys they do not, and the velocity is
    /// not continuous across a host's keys: a frame is stepped with the newest key's tangent
    /// one-sided, and the next key changes it afterwards. A checkpoint does not keep the
    /// host's keys: a resumed run is driven again, and a Run restored to an earlier frame
    /// (restoreFrom) keeps the keys it had, so its host cannot set poses before the last.
    /// ValueError (nothing changed) for an index out of range, a collider whose track has
    /// keys past the current time, or a key its track refuses (RigidTrack::append).
    void setColliderPose(std::size_t index, const Vec3f& translateM, const Vec3f& rotateDeg);
    /// Gives vdb collider `index` another level set from the next substep on (a host stepping a
    /// deforming body's grids): checked and read as the scene would read its file
    /// (buildColliderGridSdf; `source` names where it came from in the errors). The field
    /// jumps to it between two frames, with no interpolation in time. The collider's own frame
    /// and motion stay. A checkpoint does not keep the grid (a resumed run starts from the
    /// scene's, and is given the host's again); it keeps that the field was replaced, so the
    /// resumed collider forgets the replacement's holds. buildColliderGridSdf's ValueErrors,
    /// nothing changed.
    void setColliderGrid(std::size_t index, const openvdb::FloatGrid::Ptr& grid, const std::string& source);

    /// ValueError, "<scene source>: frame k: vertex v is not finite (NaN or inf); stopping
    /// before writing it", when last() has non-finite positions; nothing otherwise.
    void throwIfNotFinite() const;

    /// Frames stepped since frame 0 (restored ones included).
    int frame() const { return mFrame; }
    /// The last frame's metrics (frame 0's before the first step).
    const FrameMetrics& last() const { return mLast; }
    const SceneDesc& scene() const { return mScene; }
    const Simulation& simulation() const { return mSim; }
    Simulation& simulation() { return mSim; }
    const ClothModel& model() const { return mSim.solver->model(); }
    /// The meter the scene's metrics.jitter asks for; null without one.
    JitterMeter* jitter() const { return mJitter.get(); }

    /// What a checkpoint takes from the run: frame, state, the effects' states, the jitter
    /// meter's. The caller adds what it owns (paths, key, frame files, metrics.csv).
    void saveTo(Checkpoint& c) const;
    /// Continues from `c` (as saveTo wrote it for this scene): frame, state, effect states and
    /// jitter history; last() becomes the restored frame's metrics (stepSeconds 0).
    /// CheckpointError (Mismatch), naming `what`, when the checkpoint's cloth or jitter meter
    /// is not this scene's; restoreEffectStates' errors.
    void restoreFrom(const Checkpoint& c, const std::string& what);

private:
    /// last() := this frame's metrics (the jitter meter is the caller's to observe).
    void measure(double stepSeconds);

    SceneDesc mScene;
    Simulation mSim;
    Vec3f mGravity{};
    std::unique_ptr<JitterMeter> mJitter;
    FrameMetrics mLast;
    int mFrame = 0;
};

} // namespace sdfcloth
