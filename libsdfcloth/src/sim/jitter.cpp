#include <sdfcloth/sim/jitter.h>

#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include "util/bytes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdfcloth {

namespace {

// A state time counts as "at or after the start" within this tolerance, s (frame times are sums
// of float frame steps: frame 50 at 100 Hz arrives as 0.49999999 s).
constexpr double kTimeTolerance = 1e-6;

double lagCorrelation(double product, double now, double prev)
{
    const double d = std::sqrt(now * prev);
    return d > 0.0 ? std::clamp(product / d, -1.0, 1.0) : 0.0;
}

void appendNumber(std::string& out, double v)
{
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    out += buf;
}

} // namespace

std::string JitterSummary::describe() const
{
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "jitter: %zu steps from %.3g s, %.0f contact vertices (phi < %.3g m): normal motion RMS %.3e m, "
                  "peak %.3e m, lag-1 correlation %+.2f; phi 2nd difference RMS %.3e m; tangential motion %.3e m/step; "
                  "max penetration %.3e m",
                  steps, startTimeS, meanContactVertices, contactThresholdM, rmsNormalMotionM, peakNormalMotionM,
                  normalMotionLag1, rmsPhiSecondDiffM, meanTangentialMotionM, double(maxPenetrationM));
    return buf;
}

JitterMeter::JitterMeter(std::size_t vertexCount, const ColliderEffect& collider, const JitterSettings& settings)
    : mCollider(collider), mSettings(settings), mVertexCount(vertexCount)
{
    const float thickness = collider.settings().detect.thickness;
    const float distance = settings.contactDistanceM ? *settings.contactDistanceM : thickness;
    if (!std::isfinite(distance) || distance < 0.f) {
        throw ValueError("jitter: contact distance must be finite and >= 0 (got " + std::to_string(distance) + ")");
    }
    if (!std::isfinite(settings.startTimeS) || settings.startTimeS < 0.0) {
        throw ValueError("jitter: start time must be finite and >= 0 (got " + std::to_string(settings.startTimeS) + ")");
    }
    if (settings.traceVertex && *settings.traceVertex >= vertexCount) {
        throw ValueError("jitter: trace vertex " + std::to_string(*settings.traceVertex) + " is out of range (the cloth has " +
                         std::to_string(vertexCount) + " vertices)");
    }
    mThreshold = thickness + distance;
    mLocal.assign(vertexCount, Vec3f{});
    mNormal.assign(vertexCount, Vec3f{});
    mPhi.assign(vertexCount, 0.f);
    mPhiPrev.assign(vertexCount, 0.f);
    mContact.assign(vertexCount, 0);
    mContactPrev.assign(vertexCount, 0);
    mDn.assign(vertexCount, 0.0);
    mHasDn.assign(vertexCount, 0);
    mScratchLocal.resize(vertexCount);
    mScratchGrad.resize(vertexCount);
    mScratchPhi.resize(vertexCount);
    mSummary.startTimeS = settings.startTimeS;
    mSummary.contactThresholdM = mThreshold;
}

const JitterStep& JitterMeter::observe(const ClothState& state, int frame)
{
    const std::size_t n = mVertexCount;
    if (state.x.size() != n) {
        throw ValueError("jitter: the state has " + std::to_string(state.x.size()) + " vertices, the meter " +
                         std::to_string(n));
    }
    const RigidTransform T = mCollider.transformAt(state.time);
    for (std::size_t i = 0; i < n; ++i) mScratchLocal[i] = T.applyInverse(state.x[i]);
    mCollider.sdf().wsSample(mScratchLocal.data(), n, mScratchPhi.data(), mScratchGrad.data());

    JitterStep s;
    s.frame = frame;
    s.timeS = state.time;
    s.inWindow = mObserved >= 1 && state.time >= mSettings.startTimeS - kTimeTolerance;

    double sumSq = 0.0, sumTangential = 0.0, peak = 0.0, sumSecondSq = 0.0;
    double lagProduct = 0.0, lagNow = 0.0, lagPrev = 0.0;
    float maxPen = 0.f;
    for (std::size_t i = 0; i < n; ++i) {
        const float phi = mScratchPhi[i];
        const Vec3f g = mScratchGrad[i];
        const float gl = length(g);
        const Vec3f normal = (std::isfinite(gl) && gl > 1e-12f) ? g / gl : Vec3f{};
        const bool finite = std::isfinite(phi) && std::isfinite(mScratchLocal[i].x) &&
                            std::isfinite(mScratchLocal[i].y) && std::isfinite(mScratchLocal[i].z);
        // A zero gradient is a grid's saturated far field (beyond its narrow band, which may
        // end below the threshold): far from the solid, not in contact.
        const bool contact = finite && phi < mThreshold && lengthSq(normal) > 0.f;
        if (finite && phi < 0.f) maxPen = std::max(maxPen, -phi);
        if (contact) ++s.contactVertices;

        bool hasDn = false;
        if (mObserved >= 1 && contact && mContact[i]) {
            // The contact normal over the step: the mean of the normals at both ends (the
            // midpoint's to second order), so sliding over a curved surface reads as tangential.
            Vec3f nm = normal + mNormal[i];
            float nl = length(nm);
            if (!(nl > 1e-12f)) {
                nm = lengthSq(normal) > 0.f ? normal : mNormal[i];
                nl = length(nm);
            }
            if (nl > 1e-12f) {
                const double nx = double(nm.x) / nl, ny = double(nm.y) / nl, nz = double(nm.z) / nl;
                const double dx = double(mScratchLocal[i].x) - double(mLocal[i].x);
                const double dy = double(mScratchLocal[i].y) - double(mLocal[i].y);
                const double dz = double(mScratchLocal[i].z) - double(mLocal[i].z);
                const double dn = dx * nx + dy * ny + dz * nz;
                const double tx = dx - dn * nx, ty = dy - dn * ny, tz = dz - dn * nz;
                sumSq += dn * dn;
                peak = std::max(peak, std::fabs(dn));
                sumTangential += std::sqrt(tx * tx + ty * ty + tz * tz);
                ++s.motionSamples;
                if (mHasDn[i]) {
                    lagProduct += dn * mDn[i];
                    lagNow += dn * dn;
                    lagPrev += mDn[i] * mDn[i];
                    ++s.lagSamples;
                }
                mDn[i] = dn; // read above, so it can be overwritten here
                hasDn = true;
            }
        }
        mHasDn[i] = hasDn;
        if (mObserved >= 2 && contact && mContact[i] && mContactPrev[i]) {
            const double d2 = double(phi) - 2.0 * double(mPhi[i]) + double(mPhiPrev[i]);
            sumSecondSq += d2 * d2;
            ++s.secondDiffSamples;
        }
    }
    if (s.motionSamples) {
        s.rmsNormalMotionM = std::sqrt(sumSq / double(s.motionSamples));
        s.peakNormalMotionM = peak;
        s.meanTangentialMotionM = sumTangential / double(s.motionSamples);
    }
    if (s.secondDiffSamples) s.rmsPhiSecondDiffM = std::sqrt(sumSecondSq / double(s.secondDiffSamples));
    s.lagProductM2 = lagProduct;
    s.lagSquareNowM2 = lagNow;
    s.lagSquarePrevM2 = lagPrev;
    s.normalMotionLag1 = lagCorrelation(lagProduct, lagNow, lagPrev);
    s.maxPenetrationM = maxPen;
    if (mSettings.traceVertex) {
        const std::uint32_t v = *mSettings.traceVertex;
        s.hasTrace = true;
        s.tracePhiM = mScratchPhi[v];
        s.tracePositionM = state.x[v];
        s.traceInContact = std::isfinite(mScratchPhi[v]) && mScratchPhi[v] < mThreshold;
    }

    if (s.inWindow) {
        JitterSummary& w = mSummary;
        ++w.steps;
        mSumContacts += double(s.contactVertices);
        mSumSq += sumSq;
        mSumTangential += sumTangential;
        mSumSecondSq += sumSecondSq;
        mSumLagProduct += lagProduct;
        mSumLagNow += lagNow;
        mSumLagPrev += lagPrev;
        w.lagSamples += s.lagSamples;
        w.normalMotionLag1 = lagCorrelation(mSumLagProduct, mSumLagNow, mSumLagPrev);
        w.motionSamples += s.motionSamples;
        w.secondDiffSamples += s.secondDiffSamples;
        w.peakNormalMotionM = std::max(w.peakNormalMotionM, s.peakNormalMotionM);
        w.maxPenetrationM = std::max(w.maxPenetrationM, s.maxPenetrationM);
        w.meanContactVertices = mSumContacts / double(w.steps);
        if (w.motionSamples) {
            w.rmsNormalMotionM = std::sqrt(mSumSq / double(w.motionSamples));
            w.meanTangentialMotionM = mSumTangential / double(w.motionSamples);
        }
        if (w.secondDiffSamples) w.rmsPhiSecondDiffM = std::sqrt(mSumSecondSq / double(w.secondDiffSamples));
    }

    // Shift the history: this observation becomes "previous".
    mPhiPrev.swap(mPhi);
    mContactPrev.swap(mContact);
    for (std::size_t i = 0; i < n; ++i) {
        const float phi = mScratchPhi[i];
        const Vec3f g = mScratchGrad[i];
        const float gl = length(g);
        mLocal[i] = mScratchLocal[i];
        mNormal[i] = (std::isfinite(gl) && gl > 1e-12f) ? g / gl : Vec3f{};
        mPhi[i] = phi;
        mContact[i] = std::isfinite(phi) && phi < mThreshold && std::isfinite(mScratchLocal[i].x) &&
                      std::isfinite(mScratchLocal[i].y) && std::isfinite(mScratchLocal[i].z);
    }
    ++mObserved;
    mSteps.push_back(s);
    return mSteps.back();
}

const char* JitterMeter::csvHeader()
{
    return "frame,time_s,contact_vertices,rms_normal_motion_m,peak_normal_motion_m,rms_phi_second_diff_m,"
           "mean_tangential_motion_m,trace_phi_m,trace_x,trace_y,trace_z,max_penetration_m\n";
}

std::string JitterMeter::csv() const
{
    std::string out = csvHeader();
    out.reserve(out.size() + mSteps.size() * 120);
    for (const JitterStep& s : mSteps) {
        out += std::to_string(s.frame);
        out += ',';
        appendNumber(out, s.timeS);
        out += ',';
        out += std::to_string(s.contactVertices);
        out += ',';
        if (s.motionSamples) appendNumber(out, s.rmsNormalMotionM);
        out += ',';
        if (s.motionSamples) appendNumber(out, s.peakNormalMotionM);
        out += ',';
        if (s.secondDiffSamples) appendNumber(out, s.rmsPhiSecondDiffM);
        out += ',';
        if (s.motionSamples) appendNumber(out, s.meanTangentialMotionM);
        out += ',';
        if (s.hasTrace) appendNumber(out, s.tracePhiM);
        for (int k = 0; k < 3; ++k) {
            out += ',';
            if (s.hasTrace) appendNumber(out, s.tracePositionM[k]);
        }
        out += ',';
        appendNumber(out, s.maxPenetrationM);
        out += '\n';
    }
    return out;
}

void JitterMeter::writeCsv(const std::string& path) const { writeFileAtomically(path, csv()); }

std::optional<double> pooledNormalMotionLag1(const std::vector<JitterStep>& steps, double fromS, double toS)
{
    double product = 0.0, now = 0.0, prev = 0.0;
    std::size_t n = 0;
    for (const JitterStep& s : steps) {
        if (s.timeS < fromS - kTimeTolerance || s.timeS > toS + kTimeTolerance) continue;
        product += s.lagProductM2;
        now += s.lagSquareNowM2;
        prev += s.lagSquarePrevM2;
        n += s.lagSamples;
    }
    if (n == 0 || !(now * prev > 0.0)) return std::nullopt;
    return lagCorrelation(product, now, prev);
}

std::string JitterMeter::saveState() const
{
    static_assert(std::is_trivially_copyable_v<JitterStep> && std::is_trivially_copyable_v<JitterSummary>);
    bytes::Writer w;
    w.pod(std::uint64_t(mVertexCount));
    w.vec(mLocal);
    w.vec(mNormal);
    w.vec(mPhi);
    w.vec(mPhiPrev);
    w.vec(mContact);
    w.vec(mContactPrev);
    w.vec(mDn);
    w.vec(mHasDn);
    w.pod(std::int32_t(mObserved));
    w.vec(mSteps);
    w.pod(mSummary);
    w.pod(mSumSq);
    w.pod(mSumTangential);
    w.pod(mSumSecondSq);
    w.pod(mSumContacts);
    w.pod(mSumLagProduct);
    w.pod(mSumLagNow);
    w.pod(mSumLagPrev);
    return w.take();
}

void JitterMeter::restoreState(const std::string& state)
{
    bytes::Reader r(state, "jitter meter state");
    if (r.pod<std::uint64_t>() != mVertexCount) r.fail("saved for another vertex count");
    auto local = r.vec<Vec3f>();
    auto normal = r.vec<Vec3f>();
    auto phi = r.vec<float>();
    auto phiPrev = r.vec<float>();
    auto contact = r.vec<std::uint8_t>();
    auto contactPrev = r.vec<std::uint8_t>();
    auto dn = r.vec<double>();
    auto hasDn = r.vec<std::uint8_t>();
    const int observed = r.pod<std::int32_t>();
    auto steps = r.vec<JitterStep>();
    const JitterSummary summary = r.pod<JitterSummary>();
    const double sumSq = r.pod<double>(), sumTangential = r.pod<double>(), sumSecondSq = r.pod<double>(),
                 sumContacts = r.pod<double>();
    const double sumLagProduct = r.pod<double>(), sumLagNow = r.pod<double>(), sumLagPrev = r.pod<double>();
    r.finish();
    const std::size_t n = mVertexCount;
    if (local.size() != n || normal.size() != n || phi.size() != n || phiPrev.size() != n || contact.size() != n ||
        contactPrev.size() != n || dn.size() != n || hasDn.size() != n || observed < 0 || std::size_t(observed) != steps.size()) {
        r.fail("inconsistent array sizes");
    }
    mLocal = std::move(local);
    mNormal = std::move(normal);
    mPhi = std::move(phi);
    mPhiPrev = std::move(phiPrev);
    mContact = std::move(contact);
    mContactPrev = std::move(contactPrev);
    mDn = std::move(dn);
    mHasDn = std::move(hasDn);
    mObserved = observed;
    mSteps = std::move(steps);
    mSummary = summary;
    mSumSq = sumSq;
    mSumTangential = sumTangential;
    mSumSecondSq = sumSecondSq;
    mSumContacts = sumContacts;
    mSumLagProduct = sumLagProduct;
    mSumLagNow = sumLagNow;
    mSumLagPrev = sumLagPrev;
}

} // namespace sdfcloth
