#include <sdfcloth/run/run.h>

#include <sdfcloth/util/errors.h>

#include <chrono>
#include <utility>

namespace sdfcloth {

Run::Run(SceneDesc scene) : mScene(std::move(scene))
{
    mSim = buildSimulation(mScene);
    if (!mSim.solver) throw ValueError(mScene.sourceName + ": the scene built no solver");
    mGravity = mScene.effects.gravity ? mScene.effects.gravity->accelerationMPerS2 : Vec3f{};
    mJitter = makeJitterMeter(mScene, mSim);
    measure(0.0);
    if (mJitter) mJitter->observe(mSim.state, mFrame);
}

void Run::measure(double stepSeconds)
{
    mLast = measureFrame(model(), mSim.state, mGravity);
    addContactMetrics(mLast, {mSim.colliders.begin(), mSim.colliders.end()});
    mLast.frame = mFrame;
    mLast.stepSeconds = stepSeconds;
}

const FrameMetrics& Run::step()
{
    const auto t0 = std::chrono::steady_clock::now();
    mSim.solver->step(mSim.state, mSim.frameDt);
    const double stepSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++mFrame;
    measure(stepSeconds);
    if (mJitter) mJitter->observe(mSim.state, mFrame);
    return mLast;
}

void Run::setColliderPose(std::size_t index, const Vec3f& translateM, const Vec3f& rotateDeg)
{
    const std::string who = mScene.sourceName + ": collider " + std::to_string(index);
    if (index >= mSim.colliders.size())
        throw ValueError(who + ": no such collider (the scene has " + std::to_string(mSim.colliders.size()) + ")");
    ColliderEffect& c = *mSim.colliders[index];
    const double now = mSim.state.time;
    // The end of the next frame, as Solver::step will reach it.
    const RigidKey next{now + double(mSim.frameDt), translateM, rotateDeg};
    const auto& motion = c.settings().motion;
    try {
        if (motion && motion->keys().back().time > now)
            throw ValueError("its track has keys up to t = " + std::to_string(motion->keys().back().time) +
                             " s, past the current time " + std::to_string(now) + " s");
        if (!motion || motion->keys().back().time < now) {
            RigidKey hold = motion ? motion->keys().back() : RigidKey{};
            hold.time = now;
            // Both keys or neither: check the new one against the held pose first.
            RigidTrack trial({hold}, motion ? motion->settings() : RigidTrackSettings{});
            trial.append(next);
            c.appendMotionKey(hold);
        }
        c.appendMotionKey(next);
    } catch (const ValueError& e) {
        throw ValueError(who + ": " + e.what());
    }
}

void Run::setColliderGrid(std::size_t index, const openvdb::FloatGrid::Ptr& grid, const std::string& source)
{
    SdfPtr sdf = buildColliderGridSdf(mScene, index, grid, source);
    mSim.colliders[index]->setSdf(std::move(sdf));
}

void Run::throwIfNotFinite() const
{
    if (!mLast.nonFinite) return;
    throw ValueError(mScene.sourceName + ": frame " + std::to_string(mLast.frame) + ": vertex " +
                     std::to_string(mLast.firstBadVertex) + " is not finite (NaN or inf); stopping before writing it");
}

void Run::saveTo(Checkpoint& c) const
{
    c.frame = mFrame;
    c.state = mSim.state;
    c.effects = saveEffectStates(*mSim.solver);
    c.jitter = mJitter ? mJitter->saveState() : std::string();
}

void Run::restoreFrom(const Checkpoint& c, const std::string& what)
{
    if (c.state.x.size() != model().vertexCount() || bool(mJitter) != !c.jitter.empty()) {
        throw CheckpointError(CheckpointError::Kind::Mismatch, what + ": the checkpoint's cloth or metrics do not match the scene's");
    }
    mSim.state = c.state;
    restoreEffectStates(*mSim.solver, c.effects, what);
    if (mJitter) mJitter->restoreState(c.jitter);
    mFrame = c.frame;
    measure(0.0); // its jitter observation is in the restored history
}

} // namespace sdfcloth
