// The paper's experiment as numbers (method.md section 5): how much cloth vertices resting on or
// sliding over one collider move along the contact normal from one frame step to the next.
//
// A JitterMeter is fed the state after every frame step (observe()). Per step it measures, over
// the vertices in contact with its collider:
//   - the motion along the contact normal (RMS and peak): the paper's Fig. 7 "average position
//     change", restricted to the part that is jitter rather than sliding;
//   - the second time difference of each contact vertex's phi, phi_k - 2 phi_{k-1} + phi_{k-2}
//     (only where the vertex was in contact at all three steps): zero for motion at constant
//     speed, even over a curved surface, so it separates jitter from smooth motion;
//   - the lag-1 correlation of each contact vertex's normal motion with its own motion one step
//     before: what tells jitter from creep. A vertex that shakes about a rest point moves back
//     and forth (-1 for a strict alternation, -0.5 for frame-to-frame noise about a fixed
//     point), one that creeps or settles moves the same way every step (+1); RMS normal motion
//     alone counts both;
//   - the mean tangential motion (sliding should be the same for every response);
//   - the deepest penetration below phi = 0 at vertices;
//   - phi and the world position of one chosen vertex (the paper's Fig. 5 height trace).
// and it accumulates the same over a window of steps that starts at a given time.
//
// Everything is measured in the collider's own frame (x_local = T(t)^-1 x, t the state's time),
// so for a moving collider the motion of its surface is subtracted: a vertex carried along by
// the collider does not move. Results are deterministic: sums are in double, serial, in vertex
// order (the SDF batch query is itself deterministic).
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sdfcloth {

struct JitterSettings {
    /// A vertex is in contact when phi < thickness + contactDistance, m (>= 0, finite). Unset:
    /// the collider's thickness (so "in contact" reaches one thickness beyond the shell).
    std::optional<float> contactDistanceM;
    /// Steps whose state time is >= this, s, make up the summary window (>= 0, finite).
    double startTimeS = 0.0;
    /// The vertex whose phi and position are traced (Fig. 5); unset: no trace.
    std::optional<std::uint32_t> traceVertex;
};

/// One observed state. The motion fields compare it with the state observed before it; they
/// are 0 with their sample count 0 when nothing could be compared (the first observation, or
/// no vertex in contact at the steps needed).
struct JitterStep {
    int frame = 0;                 ///< as passed to observe()
    double timeS = 0.0;            ///< state.time, s
    bool inWindow = false;         ///< timeS >= startTimeS and a previous observation exists
    std::size_t contactVertices = 0; ///< vertices in contact now
    std::size_t motionSamples = 0;   ///< vertices in contact now and at the previous step
    double rmsNormalMotionM = 0.0;   ///< m, RMS over motionSamples of the normal motion
    double peakNormalMotionM = 0.0;  ///< m, max |normal motion| over motionSamples
    double meanTangentialMotionM = 0.0; ///< m, mean |tangential motion| over motionSamples
    /// Vertices with a normal-motion sample now and at the previous step (in contact at this and
    /// the two previous steps), and over them the sums of dn_k dn_{k-1}, dn_k^2 and dn_{k-1}^2,
    /// m^2 (dn: the normal motion), so windows can pool them.
    std::size_t lagSamples = 0;
    double lagProductM2 = 0.0, lagSquareNowM2 = 0.0, lagSquarePrevM2 = 0.0;
    /// lagProduct / sqrt(lagSquareNow * lagSquarePrev), in [-1, 1] (0 without samples or
    /// motion): < 0 normal motion that reverses (jitter), > 0 motion that keeps its direction
    /// (creep, settling).
    double normalMotionLag1 = 0.0;
    std::size_t secondDiffSamples = 0;  ///< vertices in contact at this and the two previous steps
    double rmsPhiSecondDiffM = 0.0;     ///< m, RMS of phi_k - 2 phi_{k-1} + phi_{k-2}
    float maxPenetrationM = 0.f;        ///< m, max over all vertices of max(0, -phi)
    bool hasTrace = false;              ///< a trace vertex is set
    float tracePhiM = 0.f;              ///< m, phi of the trace vertex (collider frame)
    Vec3f tracePositionM{};             ///< m, world position of the trace vertex
    bool traceInContact = false;
};

/// The window: every step with inWindow, pooled over (vertex, step) samples.
struct JitterSummary {
    std::size_t steps = 0;            ///< steps in the window
    double startTimeS = 0.0;          ///< the window's start setting, s
    double contactThresholdM = 0.0;   ///< m, thickness + contact distance
    double meanContactVertices = 0.0; ///< mean over window steps of contactVertices
    std::size_t motionSamples = 0;
    double rmsNormalMotionM = 0.0;    ///< m, RMS over all window samples
    double peakNormalMotionM = 0.0;   ///< m, max over all window samples
    double meanTangentialMotionM = 0.0; ///< m, mean over all window samples
    std::size_t lagSamples = 0;
    double normalMotionLag1 = 0.0;    ///< JitterStep::normalMotionLag1 pooled over the window
    std::size_t secondDiffSamples = 0;
    double rmsPhiSecondDiffM = 0.0;   ///< m, RMS over all window samples
    float maxPenetrationM = 0.f;      ///< m, max over window steps
    /// "jitter: 180 steps from 0.5 s, 441 contact vertices: normal motion RMS 8.0e-05 m, ..."
    std::string describe() const;
};

class JitterMeter {
public:
    /// `collider` must outlive the meter (it is read at every observe()). Throws ValueError for
    /// an out-of-range setting or a trace vertex >= vertexCount.
    JitterMeter(std::size_t vertexCount, const ColliderEffect& collider, const JitterSettings& settings = {});

    /// Measures `state` (taken at state.time) against the previous observation and returns
    /// the step (also kept in steps()). Throws ValueError when the state's vertex count differs.
    const JitterStep& observe(const ClothState& state, int frame);

    const std::vector<JitterStep>& steps() const { return mSteps; }
    const JitterSummary& summary() const { return mSummary; }
    const JitterSettings& settings() const { return mSettings; }
    /// thickness + contact distance, m.
    float contactThreshold() const { return mThreshold; }

    /// jitter.csv: a header and one row per observed step. Columns: frame, time_s,
    /// contact_vertices, rms_normal_motion_m, peak_normal_motion_m, rms_phi_second_diff_m,
    /// mean_tangential_motion_m, trace_phi_m, trace_x, trace_y, trace_z, max_penetration_m.
    /// A value without samples (or without a trace vertex) is an empty field.
    std::string csv() const;
    static const char* csvHeader();
    /// Writes csv() to `path` atomically (util/atomic_file.h); IoError on failure.
    void writeCsv(const std::string& path) const;

    /// Everything observe() keeps (the previous two observations, every step so far, the
    /// window sums) as bytes, for checkpoints (run/checkpoint.h); restoreState() on a meter
    /// built the same way makes later observations, steps() and csv() bitwise those of the
    /// uninterrupted meter. restoreState throws FormatError for bytes from another meter.
    std::string saveState() const;
    void restoreState(const std::string& state);

private:
    const ColliderEffect& mCollider;
    JitterSettings mSettings;
    std::size_t mVertexCount;
    float mThreshold;

    // Per vertex, the previous observation (collider frame): position, unit normal (zero when
    // the gradient vanished), phi, in contact; phi and contact also of the one before.
    std::vector<Vec3f> mLocal, mNormal;
    std::vector<float> mPhi, mPhiPrev;
    std::vector<std::uint8_t> mContact, mContactPrev;
    // Per vertex, its normal motion at the previous observation, m, and whether it had one.
    std::vector<double> mDn;
    std::vector<std::uint8_t> mHasDn;
    std::vector<Vec3f> mScratchLocal, mScratchGrad;
    std::vector<float> mScratchPhi;
    int mObserved = 0;

    std::vector<JitterStep> mSteps;
    JitterSummary mSummary;
    // Window accumulators.
    double mSumSq = 0.0, mSumTangential = 0.0, mSumSecondSq = 0.0, mSumContacts = 0.0;
    double mSumLagProduct = 0.0, mSumLagNow = 0.0, mSumLagPrev = 0.0;
};

/// The lag-1 correlation of normal motion (JitterStep::normalMotionLag1) pooled over the steps
/// whose time lies in [fromS, toS] s; nullopt when they have no lag samples or no motion.
std::optional<double> pooledNormalMotionLag1(const std::vector<JitterStep>& steps, double fromS, double toS);

} // namespace sdfcloth
