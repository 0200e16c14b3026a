#include <sdfcloth/contact/contact.h>
#include <sdfcloth/contact/sweep.h>
#include <sdfcloth/util/errors.h>

#include "util/bytes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace sdfcloth {
namespace {

// mElementState values.
enum : std::uint8_t { kSkipped = 0, kCulled = 1, kSearched = 2, kContact = 3, kHeldClear = 4, kReused = 5 };

bool usable(const Vec3f& grad) { return lengthSq(grad) > 1e-12f; }

/// p within box, faces included (false for a NaN coordinate).
bool inBox(const BBox3f& box, const Vec3f& p)
{
    return p.x >= box.min.x && p.x <= box.max.x && p.y >= box.min.y && p.y <= box.max.y && p.z >= box.min.z &&
           p.z <= box.max.z;
}

/// An element point counts as below its corners' linear interpolation of phi only by more than
/// this times the element's radius (float round-off on a plane is ~1e-7 of it).
constexpr float kLinearTolerance = 1e-5f;

/// Items (vertices, then edges, then faces) per compaction block.
constexpr std::size_t kCompactBlock = 4096;

/// Culling holds. An element that the box test culls is tested over its corners' box grown by
/// the larger of the thickness and this times its radius, each side; while its corners stay in
/// that box (shrunk by 1% of the growth: a margin over the round-off of Sdf::wsBoxFloor's index
/// map, so the tight box's test would pass too) it is culled with no query. An element whose
/// grown box fails is tested on its tight box (and parts) alone for the next kClearRetry
/// detections; when those clear it with a floor f above the shell, it is culled with no query
/// while each corner stays within kNearShare (f - shell) / gradientBound of where it was
/// (every point of the element then moves at most that far, and phi falls at most
/// gradientBound per unit moved while it is positive). Either way a held element has no point
/// below the shell.
constexpr float kClearGrowthOfRadius = 0.25f;
constexpr std::uint8_t kClearRetry = 8;
/// A margin over the round-off of the corners' distances.
constexpr float kNearShare = 0.99f;
/// A vertex hold's gap is taken less this times the magnitudes of the sample's position and
/// phi (8 float ulps): the round-off of a sampled phi.
constexpr float kHoldRoundOff = 1e-6f;
// mClearState, low 4 bits: 0 try a grown box, 1 holds one, 2 + k wait k more detections; high
// bits: how many more times the box test is skipped (kBoxRetry after it failed).
enum : std::uint8_t { kClearNone = 0, kClearHeld = 1, kClearWait = 2 };
/// An element whose box test (tight box and parts) failed skips it, and is searched, the next
/// kBoxRetry times it reaches the test (past the centre or corner pre-check); the grown box's
/// wait (kClearRetry) does not count down meanwhile. A box that reaches below the shell (an
/// element resting on the surface) fails detection after detection, and its test costs half a
/// search; a skipped test only ever spares a search, so no contact depends on it.
constexpr std::uint8_t kBoxRetry = 3;
constexpr int kBoxRetryShift = 4;
static_assert(kClearWait + kClearRetry - 1 < (1 << kBoxRetryShift) && (kBoxRetry << kBoxRetryShift) < 256,
              "the clear state and the box retry share one byte");

/// Where an element's box reaches the shell, the boxes of its parts may not: an edge is split
/// in halves, a face in quarters by its edge midpoints, this many times at most, only where a
/// part's box fails.
constexpr int kSplitDepth = 2;

/// A lower bound (>= level) of phi over the element with corners p[0..count) (2: an edge, 3: a
/// face) when every one of its parts' boxes shows one (Sdf::wsBoxFloor), split this many times
/// more where a part's box does not; else -infinity. The parts cover the element (their
/// corners are the element's and float midpoints; wsBoxFloor's padding exceeds their
/// round-off by orders of magnitude).
float partsFloor(const Sdf& sdf, const Vec3f* p, int count, float level, int depth)
{
    constexpr float kNone = -std::numeric_limits<float>::infinity();
    const auto floorOf = [&](const Vec3f* q) {
        BBox3f box;
        for (int k = 0; k < count; ++k) box.expand(q[k]);
        const float f = sdf.wsBoxFloor(box, level);
        return f >= level || depth <= 1 ? f : partsFloor(sdf, q, count, level, depth - 1);
    };
    if (count == 2) {
        const Vec3f m = (p[0] + p[1]) * 0.5f;
        const Vec3f a[2] = {p[0], m}, b[2] = {m, p[1]};
        const float fa = floorOf(a);
        return fa >= level ? std::min(fa, floorOf(b)) : kNone;
    }
    const Vec3f m01 = (p[0] + p[1]) * 0.5f, m12 = (p[1] + p[2]) * 0.5f, m20 = (p[2] + p[0]) * 0.5f;
    const Vec3f parts[4][3] = {{p[0], m01, m20}, {m01, p[1], m12}, {m20, m12, p[2]}, {m01, m12, m20}};
    float least = std::numeric_limits<float>::infinity();
    for (const auto& q : parts) {
        least = std::min(least, floorOf(q));
        if (!(least >= level)) return kNone;
    }
    return least;
}

// mElementSwept values.
enum : std::uint8_t { kNotSwept = 0, kSwept = 1, kSweptContact = 2 };

/// The element's corners at time t of its motion from a to b.
struct Corners {
    Vec3f p[3];
};
Corners cornersAt(const Vec3f* a, const Vec3f* b, int count, float t)
{
    Corners c;
    for (int k = 0; k < count; ++k) c.p[k] = a[k] + (b[k] - a[k]) * t;
    return c;
}

template <typename Q>
ClosestPoint closestPoint(Q& sdf, const Corners& c, int count, const ClosestPointSettings& search)
{
    return count == 2 ? closestPointOnEdge(sdf, c.p[0], c.p[1], search)
                      : closestPointOnTriangle(sdf, c.p[0], c.p[1], c.p[2], search);
}

/// Sweeps one edge (count 2) or face (count 3) from corners a to corners b against the shell
/// phi = limit. Returns false when it does not reach the shell, or reaches it somewhere an
/// element contact does not belong (at a corner or side, or where phi is linear over the
/// element: the vertex and edge contacts and sweeps hold those), or ends above the tangent
/// plane there anyway. Else *out is the swept contact (see ContactDetector::detect).
/// *swept says whether the search ran at all (fast and within reach).
template <typename Q>
bool sweepElement(Q& sdf, const BBox3f& solidBounds, const Vec3f* a, const Vec3f* b, int count, float limit,
                  float thickness, float interiorWeight, float gradientBound, const ClosestPointSettings& search,
                  ClosestPoint* out, bool* swept)
{
    *swept = false;
    // Any point of the element moves at most as far as its fastest corner (weights are
    // convex), which bounds how fast phi can fall along the sweep.
    float travel = 0.f;
    for (int k = 0; k < count; ++k) travel = std::max(travel, length(b[k] - a[k]));
    if (!(travel > thickness)) return false; // the discrete detection at b sees this one
    // Nowhere near the solid's box (Sdf::wsBounds) grown by the shell: a grid reads its
    // saturated background there, which would make the advancement below crawl (a cloth
    // falling from far above would pay a full sweep per element and substep).
    BBox3f box;
    for (int k = 0; k < count; ++k) box.expand(a[k]), box.expand(b[k]);
    if (box.min.x - limit > solidBounds.max.x || box.max.x + limit < solidBounds.min.x ||
        box.min.y - limit > solidBounds.max.y || box.max.y + limit < solidBounds.min.y ||
        box.min.z - limit > solidBounds.max.z || box.max.z + limit < solidBounds.min.z)
        return false;
    // The whole motion lies in the sphere around every start and end corner.
    Vec3f center{};
    for (int k = 0; k < count; ++k) center += a[k] + b[k];
    center = center / float(2 * count);
    float radius = 0.f;
    for (int k = 0; k < count; ++k) radius = std::max({radius, length(a[k] - center), length(b[k] - center)});
    if (canCull(sdf.wsValue(center), BoundingSphere{center, radius}, limit, gradientBound)) return false;
    *swept = true;
    const float tolerance = std::max(kSweepTolerance * thickness, 1e-6f);
    float t = 0.f;
    ClosestPoint hit;
    bool reached = false;
    for (int step = 0; step < kSweepSteps; ++step) {
        hit = closestPoint(sdf, cornersAt(a, b, count, t), count, search);
        const float gap = hit.phi - limit;
        if (gap <= tolerance) {
            reached = true;
            break;
        }
        t += gap / (gradientBound * travel);
        if (t >= 1.f) break;
    }
    if (!reached || !usable(hit.gradient)) return false;
    const Corners c = cornersAt(a, b, count, t);
    bool inside = true;
    float interpolated = 0.f;
    for (int k = 0; k < count; ++k) {
        inside = inside && hit.w[k] > interiorWeight;
        interpolated += hit.w[k] * sdf.wsValue(c.p[k]);
    }
    const BoundingSphere bs = count == 2 ? boundingSphere(c.p[0], c.p[1]) : boundingSphere(c.p[0], c.p[1], c.p[2]);
    if (!inside || !(hit.phi < interpolated - kLinearTolerance * bs.radius)) return false;
    const Vec3f n = hit.gradient / length(hit.gradient);
    Vec3f end = b[0] * hit.w[0];
    for (int k = 1; k < count; ++k) end += b[k] * hit.w[k];
    const float phiEnd = hit.phi + dot(n, end - hit.point);
    if (!(phiEnd < limit)) return false; // ends on the outer side of the tangent plane: nothing to hold
    out->point = end;
    out->phi = phiEnd;
    out->gradient = n;
    std::copy(hit.w, hit.w + 3, out->w);
    out->iterations = hit.iterations;
    return true;
}

} // namespace

const char* toString(ContactSet s)
{
    switch (s) {
    case ContactSet::Vertex: return "vertex";
    case ContactSet::VertexEdge: return "vertex+edge";
    case ContactSet::VertexEdgeFace: return "vertex+edge+face";
    }
    return "?";
}

void ContactBuffer::clear()
{
    kind.clear();
    vertices.clear();
    weights.clear();
    point.clear();
    normal.clear();
    phi.clear();
    overflow = 0;
    stats = {};
}

void ContactBuffer::reserve(std::size_t capacity)
{
    kind.reserve(capacity);
    vertices.reserve(capacity);
    weights.reserve(capacity);
    point.reserve(capacity);
    normal.reserve(capacity);
    phi.reserve(capacity);
}

SettingCheck ContactDetectSettings::check() const
{
    return firstIssue({checkNonNegative("thickness", thickness), checkNonNegative("margin", margin),
                       checkHalfOpen("element_slack", elementSlack, 0.f, 1.f, "[0, 1)"),
                       checkHalfOpen("interior_weight", interiorWeight, 0.f, 1.f / 3.f, "[0, 1/3)"),
                       firstIssue({search.check()}, "search.")});
}

void ContactDetectSettings::validate() const
{
    if (const SettingCheck i = check()) throw ValueError("contacts: " + i->key + ": " + i->problem);
}

ContactDetector::ContactDetector(const ClothModel& model, const ContactDetectSettings& s) : mSettings(s)
{
    s.validate();
    const std::size_t nv = model.vertexCount();
    mVertexPhi.resize(nv);
    mVertexGrad.resize(nv);
    if (s.culling) {
        mVertexRef.resize(nv);
        mVertexAllowSq.assign(nv, -1.f);
        mVertexHeld.assign(nv, 0);
        mVertexSearched.reset(new std::atomic<std::uint8_t>[nv]);
        for (std::size_t i = 0; i < nv; ++i) mVertexSearched[i].store(0, std::memory_order_relaxed);
    }
    const std::size_t ne = s.set != ContactSet::Vertex ? model.edges.size() : 0;
    const std::size_t nt = s.set == ContactSet::VertexEdgeFace ? model.rest.triangles.size() : 0;
    const std::size_t nel = ne + nt;
    mBlockOffset.resize((nv + nel + kCompactBlock - 1) / kCompactBlock + 1);
    mBlockStats.resize(mBlockOffset.size());
    if (nel) {
        if (s.continuous) {
            mElementSwept.resize(nel);
            mVertexFast.resize(nv);
        }
        mCenters.resize(nel);
        mRadii.resize(nel);
        if (s.culling) {
            mCenterPhi.resize(nel);
            mClearBox.resize(nel);
            mClearState.assign(nel, kClearNone);
            mNearRef.resize(nel);
            mNearSq.assign(nel, -1.f);
        }
        mElementHit.resize(nel);
        mElementState.resize(nel);
        if (s.warmStart) {
            mWarmWeights.resize(nel);
            mWarmValid.assign(nel, 0);
            if (s.reuseSearches) {
                mReuseRef.resize(nel);
                mReuseSq.assign(nel, -1.f);
            }
        }
    }
}

bool ContactDetector::culled(std::size_t element) const
{
    if (element >= mElementState.size()) return false;
    const std::uint8_t state = mElementState[element];
    return state == kCulled || state == kHeldClear;
}

bool ContactDetector::reused(std::size_t element) const
{
    return element < mElementState.size() && mElementState[element] == kReused;
}

void ContactDetector::fieldChanged()
{
    mStateSdf = nullptr;
    mStateAdopt = false;
}

void ContactDetector::resetWarmStart()
{
    std::fill(mWarmValid.begin(), mWarmValid.end(), std::uint8_t(0));
    std::fill(mReuseSq.begin(), mReuseSq.end(), -1.f);
}

std::string ContactDetector::saveState() const
{
    if (mWarmValid.empty() && mClearState.empty()) return {};
    bytes::Writer w;
    w.vec(mWarmWeights);
    w.vec(mWarmValid);
    w.vec(mClearBox);
    w.vec(mClearState);
    w.vec(mNearRef);
    w.vec(mNearSq);
    w.vec(mReuseRef);
    w.vec(mReuseSq);
    return w.take();
}

void ContactDetector::restoreState(const std::string& state)
{
    if (mWarmValid.empty() && mClearState.empty()) {
        if (!state.empty()) throw FormatError("contact detector state: saved, but this detector keeps none");
        return;
    }
    bytes::Reader r(state, "contact detector state");
    auto weights = r.vec<std::array<float, 3>>();
    auto valid = r.vec<std::uint8_t>();
    auto clearBox = r.vec<BBox3f>();
    auto clearState = r.vec<std::uint8_t>();
    auto nearRef = r.vec<std::array<Vec3f, 3>>();
    auto nearSq = r.vec<float>();
    auto reuseRef = r.vec<std::array<Vec3f, 3>>();
    auto reuseSq = r.vec<float>();
    r.finish();
    if (weights.size() != mWarmWeights.size() || valid.size() != mWarmValid.size() ||
        clearBox.size() != mClearBox.size() || clearState.size() != mClearState.size() ||
        nearRef.size() != mNearRef.size() || nearSq.size() != mNearSq.size() || reuseRef.size() != mReuseRef.size() ||
        reuseSq.size() != mReuseSq.size())
        throw FormatError("contact detector state: saved for " + std::to_string(std::max(valid.size(), clearState.size())) +
                          " elements with warm starts " + (valid.empty() ? "off" : "on") + ", reuse " +
                          (reuseSq.empty() ? "off" : "on") + " and culling " + (clearState.empty() ? "off" : "on") +
                          "; this detector has " + std::to_string(std::max(mWarmValid.size(), mClearState.size())) +
                          " with warm starts " + (mWarmValid.empty() ? "off" : "on") + ", reuse " +
                          (mReuseSq.empty() ? "off" : "on") + " and culling " + (mClearState.empty() ? "off" : "on"));
    mWarmWeights = std::move(weights);
    mWarmValid = std::move(valid);
    mClearBox = std::move(clearBox);
    mClearState = std::move(clearState);
    mNearRef = std::move(nearRef);
    mNearSq = std::move(nearSq);
    mReuseRef = std::move(reuseRef);
    mReuseSq = std::move(reuseSq);
    mStateSdf = nullptr;
    mStateAdopt = true;
}

void ContactDetector::detect(const ClothModel& model, const Sdf& sdf, const Vec3f* x, ContactBuffer& out,
                             const Vec3f* xStart)
{
    const ContactDetectSettings& s = mSettings;
    const std::size_t nv = model.vertexCount();
    const std::size_t ne = s.set != ContactSet::Vertex ? model.edges.size() : 0;
    const std::size_t nt = s.set == ContactSet::VertexEdgeFace ? model.rest.triangles.size() : 0;
    const std::size_t nel = ne + nt;
    const float limit = s.thickness + s.margin;
    const float elementLimit = s.thickness * (1.f - s.elementSlack) + s.margin;
    const float gradientBound = sdf.gradientBound();
    const float* invMass = model.invMass.data();
    const auto& edges = model.edges;
    const auto& tris = model.rest.triangles;

    // The arrays keep their size until the compaction resizes them to the contacts found, so a
    // detection finding about as many as the last one initialises no entries serially (every
    // kept entry is written by the compaction).
    out.overflow = 0;
    out.stats = {};
    // A hold, and a kept search result, is good only for the field it was found on (an Sdf
    // never changes); restored ones are the next field's. Vertex holds are not restored.
    if (mStateSdf != &sdf) {
        if (!mStateAdopt) {
            std::fill(mClearState.begin(), mClearState.end(), kClearNone);
            std::fill(mNearSq.begin(), mNearSq.end(), -1.f);
            std::fill(mReuseSq.begin(), mReuseSq.end(), -1.f);
        }
        std::fill(mVertexAllowSq.begin(), mVertexAllowSq.end(), -1.f);
        mStateSdf = &sdf;
    }
    mStateAdopt = false;
    const bool vertexHolds = !mVertexAllowSq.empty();
    if (vertexHolds) {
        // A vertex whose sample showed phi above the shell is not sampled again while it stays
        // within kNearShare (phi - limit) / gradientBound of where it was: phi cannot have
        // fallen to the shell, so it makes no contact, and its kept sample (above the shell,
        // as it still is) answers the corner pre-check of culling the same way. A search
        // samples its corners again (cornerSample below), so no result depends on a hold.
        const float allowScale = kNearShare / gradientBound;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const tbb::blocked_range<std::size_t>& r) {
            std::unique_ptr<SdfReader> reader;
            bool asked = false;
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                // (A corner of an element searched last time is likely one again: sampled here,
                // once, rather than by each of its elements' searches.)
                const bool searched = mVertexSearched[i].load(std::memory_order_relaxed) != 0;
                if (searched) mVertexSearched[i].store(0, std::memory_order_relaxed);
                if (!searched && mVertexAllowSq[i] >= 0.f && lengthSq(x[i] - mVertexRef[i]) <= mVertexAllowSq[i]) {
                    mVertexHeld[i] = 1;
                    continue;
                }
                mVertexHeld[i] = 0;
                if (!asked) reader = sdf.reader(), asked = true;
                Vec3f g;
                const float phi = reader ? reader->wsValueAndGradient(x[i], &g) : sdf.wsValueAndGradient(x[i], &g);
                mVertexPhi[i] = phi;
                mVertexGrad[i] = g;
                // Less the sample's own round-off (a float phi is a few ulps of the position's
                // and phi's magnitudes off): a held vertex stays above the shell as sampled.
                const float pad = kHoldRoundOff * (std::fabs(x[i].x) + std::fabs(x[i].y) + std::fabs(x[i].z) + std::fabs(phi));
                const float allow = allowScale * (phi - limit - pad);
                if (allow > 0.f && std::isfinite(allow * allow)) {
                    mVertexRef[i] = x[i];
                    mVertexAllowSq[i] = allow * allow;
                } else {
                    mVertexAllowSq[i] = -1.f;
                }
            }
        });
    } else {
        sdf.wsSample(x, nv, mVertexPhi.data(), mVertexGrad.data());
    }

    if (nel) {
        const bool holds = s.culling && !mClearState.empty(); // culling's holds
        const bool reuseSearch = !mReuseSq.empty();
        // Corners k of element e within sqrt(allowSq) of ref[k].
        const auto cornersNear = [&](const std::uint32_t* v, int count, const std::array<Vec3f, 3>& ref, float allowSq) {
            bool near = true;
            for (int k = 0; k < count; ++k) near = near && lengthSq(x[v[k]] - ref[std::size_t(k)]) <= allowSq;
            return near;
        };
        // Holds element e while its corners stay within `allow` of where they are now.
        const auto holdNear = [&](std::size_t e, float allow, std::array<Vec3f, 3>& ref, float& allowSq) {
            const std::uint32_t* v = e < ne ? edges[e].data() : tris[e - ne].data();
            allowSq = allow * allow;
            for (int k = 0; k < (e < ne ? 2 : 3); ++k) ref[std::size_t(k)] = x[v[k]];
        };
        // Bounding spheres; an element none of whose vertices can move makes no contact, and
        // one whose corners are still in its clear box none either.
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nel, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t e = r.begin(); e != r.end(); ++e) {
                const std::uint32_t* v = e < ne ? edges[e].data() : tris[e - ne].data();
                const int count = e < ne ? 2 : 3;
                bool movable = false;
                for (int k = 0; k < count; ++k) movable = movable || invMass[v[k]] > 0.f;
                if (!movable) {
                    mElementState[e] = kSkipped;
                    continue;
                }
                if (holds && mClearState[e] == kClearHeld) {
                    bool inside = true;
                    for (int k = 0; k < count; ++k) inside = inside && inBox(mClearBox[e], x[v[k]]);
                    if (inside) {
                        mElementState[e] = kHeldClear;
                        continue;
                    }
                    mClearState[e] = kClearNone;
                }
                if (holds && mNearSq[e] >= 0.f) {
                    if (cornersNear(v, count, mNearRef[e], mNearSq[e])) {
                        mElementState[e] = kHeldClear;
                        continue;
                    }
                    mNearSq[e] = -1.f;
                }
                if (reuseSearch && mReuseSq[e] >= 0.f) {
                    if (cornersNear(v, count, mReuseRef[e], mReuseSq[e])) {
                        mElementState[e] = kReused;
                        continue;
                    }
                    mReuseSq[e] = -1.f;
                }
                const BoundingSphere b = count == 2 ? boundingSphere(x[v[0]], x[v[1]]) : boundingSphere(x[v[0]], x[v[1]], x[v[2]]);
                mCenters[e] = b.center;
                mRadii[e] = b.radius;
                mElementState[e] = kSearched;
            }
        });
        if (s.culling) {
            // phi at the centres of the elements still to test where the centre test can pass
            // (the field rises above the shell by gradientBound times the radius somewhere:
            // not on a grid whose band is narrower than that); NaN, not sampled, elsewhere. In
            // element order, serially: a gather, cheap next to the sampling.
            const float ceiling = sdf.valueCeiling();
            mCenterIndex.clear();
            for (std::size_t e = 0; e < nel; ++e) {
                if (mElementState[e] != kSearched) continue;
                if (canCull(ceiling, BoundingSphere{mCenters[e], mRadii[e]}, elementLimit, gradientBound))
                    mCenterIndex.push_back(std::uint32_t(e));
                else
                    mCenterPhi[e] = std::numeric_limits<float>::quiet_NaN();
            }
            const std::size_t n = mCenterIndex.size();
            mCenterPoint.resize(n);
            mCenterSampled.resize(n);
            for (std::size_t i = 0; i < n; ++i) mCenterPoint[i] = mCenters[mCenterIndex[i]];
            sdf.wsSample(mCenterPoint.data(), n, mCenterSampled.data(), nullptr);
            for (std::size_t i = 0; i < n; ++i) mCenterPhi[mCenterIndex[i]] = mCenterSampled[i];
        }
        // The box test of culling: phi >= the shell over the box of the element's corners, or
        // else over its parts'. Tries the grown box first where it may (kClearGrowthOfRadius),
        // and keeps it when it holds.
        const auto boxClear = [&](std::size_t e) {
            const std::uint32_t* v = e < ne ? edges[e].data() : tris[e - ne].data();
            const int count = e < ne ? 2 : 3;
            Vec3f p[3];
            BBox3f box;
            for (int k = 0; k < count; ++k) p[k] = x[v[k]], box.expand(p[k]);
            if (holds) {
                std::uint8_t& state = mClearState[e];
                if (state >> kBoxRetryShift) {
                    state = std::uint8_t(state - (1 << kBoxRetryShift));
                    return false;
                }
                if (state == kClearNone) {
                    const float grow = std::max(s.thickness, kClearGrowthOfRadius * mRadii[e]);
                    const Vec3f g{grow, grow, grow};
                    if (sdf.wsBoxAbove(BBox3f{box.min - g, box.max + g}, elementLimit)) {
                        const Vec3f kept = g * 0.99f;
                        mClearBox[e] = BBox3f{box.min - kept, box.max + kept};
                        state = kClearHeld;
                        return true;
                    }
                    state = kClearWait + kClearRetry - 1;
                } else {
                    state = state == kClearWait ? std::uint8_t(kClearNone) : std::uint8_t(state - 1);
                }
            }
            float floor = sdf.wsBoxFloor(box, elementLimit);
            if (!(floor >= elementLimit)) floor = partsFloor(sdf, p, count, elementLimit, kSplitDepth);
            if (!(floor >= elementLimit)) {
                if (holds) mClearState[e] = std::uint8_t(mClearState[e] | (kBoxRetry << kBoxRetryShift));
                return false;
            }
            // Clear while no corner moves farther than the bound allows (Sdf::wsBoxFloor).
            const float allow = kNearShare * (floor - elementLimit) / gradientBound;
            if (holds && elementLimit > 0.f && allow > 0.f) holdNear(e, allow, mNearRef[e], mNearSq[e]);
            return true;
        };
        const float interior = s.interiorWeight;
        const bool warmStart = !mWarmValid.empty();
        const bool sweep = s.continuous && xStart != nullptr;
        const BBox3f solidBounds = sweep ? sdf.wsBounds() : BBox3f{};
        if (sweep) {
            // Which vertices moved more than the thickness: an element with none of them is not
            // swept, and a slow cloth pays this pass and a byte per corner, nothing more.
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i)
                    mVertexFast[i] = lengthSq(x[i] - xStart[i]) > s.thickness * s.thickness ? 1 : 0;
            });
        }
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nel, 64), [&](const tbb::blocked_range<std::size_t>& r) {
            // One reader for the block, asked for by its first search, if the shape has one (a
            // grid: a search's iterates, and neighbouring elements, mostly read one leaf); the
            // Sdf itself otherwise. f(queries) runs on whichever it is.
            std::unique_ptr<SdfReader> reader;
            bool asked = false;
            const auto withQueries = [&](auto&& f) {
                if (!asked) reader = sdf.reader(), asked = true;
                return reader ? f(*reader) : f(sdf);
            };
            for (std::size_t e = r.begin(); e != r.end(); ++e) {
                if (sweep) mElementSwept[e] = kNotSwept;
                if (mElementState[e] == kSkipped) continue;
                const bool heldClear = mElementState[e] == kHeldClear; // still in its clear box
                // A fast element may have crossed the shell on the way (continuous collision):
                // swept, it either makes the contact that the end positions miss, or corrects one
                // they make on the far side (the element went past the middle of a thin solid,
                // and the end's normal would push it on through).
                const auto trySweep = [&](bool endContact) {
                    if (!sweep) return;
                    const bool fast = e < ne ? (mVertexFast[edges[e][0]] | mVertexFast[edges[e][1]]) != 0
                                             : (mVertexFast[tris[e - ne][0]] | mVertexFast[tris[e - ne][1]] |
                                                mVertexFast[tris[e - ne][2]]) != 0;
                    if (!fast) return;
                    Vec3f a[3], b[3];
                    int count;
                    if (e < ne) {
                        count = 2;
                        for (int k = 0; k < 2; ++k) a[k] = xStart[edges[e][k]], b[k] = x[edges[e][k]];
                    } else {
                        count = 3;
                        for (int k = 0; k < 3; ++k) a[k] = xStart[tris[e - ne][k]], b[k] = x[tris[e - ne][k]];
                    }
                    // Nowhere on its way can the field fall to the shell (a grid's value floor,
                    // which sees past its saturated band): no sweep.
                    BBox3f motionBox;
                    for (int k = 0; k < count; ++k) motionBox.expand(a[k]), motionBox.expand(b[k]);
                    if (sdf.wsBoxAbove(motionBox, elementLimit)) return;
                    bool swept;
                    ClosestPoint hit;
                    if (withQueries([&](auto& q) {
                            return sweepElement(q, solidBounds, a, b, count, elementLimit, s.thickness, interior,
                                                gradientBound, s.search, &hit, &swept);
                        })) {
                        if (!endContact || dot(hit.gradient, mElementHit[e].gradient) < 0.f) {
                            mElementHit[e] = hit;
                            mElementState[e] = kContact;
                            mElementSwept[e] = kSweptContact;
                            return;
                        }
                    }
                    if (swept) mElementSwept[e] = kSwept;
                };
                // Culled where phi at the centre rules out the shell over the bounding sphere,
                // or else where the shape bounds phi over the element's box from below (a grid
                // whose band saturates before the sphere's radius: see Sdf::wsBoxFloor). Both
                // are exact: a culled element has no point below the shell.
                // (A centre, or for an element whose centre was not sampled a corner, already
                // inside the shell rules the second test out: the box holds it.)
                const auto cornersAbove = [&] {
                    const std::uint32_t* v = e < ne ? edges[e].data() : tris[e - ne].data();
                    const int count = e < ne ? 2 : 3;
                    bool above = true;
                    for (int k = 0; k < count; ++k) above = above && mVertexPhi[v[k]] >= elementLimit;
                    return above;
                };
                if (mElementState[e] == kReused) { // its last search still stands
                    trySweep(false);
                    continue;
                }
                bool culled = heldClear;
                if (!culled && s.culling) {
                    const BoundingSphere sphere{mCenters[e], mRadii[e]};
                    if (canCull(mCenterPhi[e], sphere, elementLimit, gradientBound)) {
                        culled = true;
                        // Every point of the element lies within the radius of the centre, so
                        // phi stays above the shell while no corner moves farther than the rest.
                        const float allow =
                            kNearShare * (mCenterPhi[e] - gradientBound * sphere.radius - elementLimit) / gradientBound;
                        if (holds && elementLimit > 0.f && allow > 0.f) holdNear(e, allow, mNearRef[e], mNearSq[e]);
                    } else {
                        culled = (mCenterPhi[e] == mCenterPhi[e] ? mCenterPhi[e] >= elementLimit : cornersAbove()) &&
                                 boxClear(e);
                    }
                }
                if (culled) {
                    if (!heldClear) mElementState[e] = kCulled;
                    trySweep(false);
                    continue;
                }
                ClosestPoint& hit = mElementHit[e];
                const float* warm = warmStart && mWarmValid[e] ? mWarmWeights[e].data() : nullptr;
                bool inside;
                float interpolated; // phi interpolated from the corners at the found point
                // The vertices' own samples: no second query, but for a held vertex, whose
                // kept sample is an older position's (the same bits as the detection's batch).
                CornerSamples corners;
                const auto cornerSample = [&](int k, std::uint32_t v) {
                    if (vertexHolds) mVertexSearched[v].store(1, std::memory_order_relaxed);
                    if (vertexHolds && mVertexHeld[v])
                        corners.phi[k] = withQueries([&](auto& q) { return q.wsValueAndGradient(x[v], &corners.grad[k]); });
                    else
                        corners.phi[k] = mVertexPhi[v], corners.grad[k] = mVertexGrad[v];
                };
                if (e < ne) {
                    const Edge& ed = edges[e];
                    for (int k = 0; k < 2; ++k) cornerSample(k, ed[std::size_t(k)]);
                    hit = withQueries(
                        [&](auto& q) { return closestPointOnEdge(q, x[ed[0]], x[ed[1]], s.search, warm, &corners); });
                    inside = hit.w[0] > interior && hit.w[1] > interior;
                    interpolated = hit.w[0] * corners.phi[0] + hit.w[1] * corners.phi[1];
                } else {
                    const Tri& t = tris[e - ne];
                    for (int k = 0; k < 3; ++k) cornerSample(k, t[std::size_t(k)]);
                    hit = withQueries([&](auto& q) {
                        return closestPointOnTriangle(q, x[t[0]], x[t[1]], x[t[2]], s.search, warm, &corners);
                    });
                    inside = hit.w[0] > interior && hit.w[1] > interior && hit.w[2] > interior;
                    interpolated = hit.w[0] * corners.phi[0] + hit.w[1] * corners.phi[1] + hit.w[2] * corners.phi[2];
                }
                if (warmStart) {
                    std::copy(hit.w, hit.w + 3, mWarmWeights[e].begin());
                    mWarmValid[e] = 1;
                }
                // Where phi is linear over the element (a plane, a flat face) the corners' own
                // contacts already hold it: an element contact only adds something where the
                // solid reaches in between them (phi dips below the corners' interpolation).
                const bool dips = hit.phi < interpolated - kLinearTolerance * mRadii[e];
                mElementState[e] = (inside && dips && hit.phi < elementLimit && usable(hit.gradient)) ? kContact : kSearched;
                // A converged search that found the element above the shell stands while no
                // corner moves far enough for phi to fall to it: the element's points move no
                // farther than its corners, and phi falls at most gradientBound per unit moved.
                if (reuseSearch && mElementState[e] == kSearched && hit.iterations < s.search.iterations &&
                    usable(hit.gradient)) {
                    const float allow = kNearShare * (hit.phi - elementLimit) / gradientBound;
                    if (allow > 0.f) holdNear(e, allow, mReuseRef[e], mReuseSq[e]);
                }
                trySweep(mElementState[e] == kContact);
            }
        });
    }

    // Compaction in a fixed order (vertices, edges, faces), in parallel over fixed blocks of
    // items: count each block's contacts, scan the counts (serial, one per block), then let
    // each block write its contacts from its offset. The blocks do not depend on the thread
    // count, so neither does the buffer.
    const std::size_t items = nv + nel;
    const std::size_t blocks = (items + kCompactBlock - 1) / kCompactBlock;
    const auto isContact = [&](std::size_t i) {
        if (i < nv) return invMass[i] > 0.f && mVertexPhi[i] < limit && usable(mVertexGrad[i]);
        return mElementState[i - nv] == kContact;
    };
    // The same pass counts each block's contacts by kind and its elements by state (integers:
    // their sum does not depend on the order), so no serial pass over the elements remains.
    const bool sweptStats = s.continuous && xStart && nel;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b) {
            std::uint32_t n = 0;
            ContactDetectStats& bs = mBlockStats[b];
            bs = {};
            for (std::size_t i = b * kCompactBlock, end = std::min(items, i + kCompactBlock); i < end; ++i) {
                const bool contact = isContact(i);
                n += contact ? 1u : 0u;
                if (i < nv) {
                    bs.vertexContacts += contact;
                    bs.verticesHeld += vertexHolds && mVertexHeld[i];
                    continue;
                }
                const std::size_t e = i - nv;
                const bool isEdge = e < ne;
                (isEdge ? bs.edgeContacts : bs.faceContacts) += contact;
                const std::uint8_t state = mElementState[e];
                bs.elementsHeldClear += state == kHeldClear;
                bs.searchesReused += state == kReused;
                if (state == kCulled || state == kHeldClear) ++(isEdge ? bs.edgesCulled : bs.facesCulled);
                else if (state != kSkipped) ++(isEdge ? bs.edgesSearched : bs.facesSearched);
                if (sweptStats) {
                    const std::uint8_t swept = mElementSwept[e];
                    if (swept != kNotSwept) ++(isEdge ? bs.edgesSwept : bs.facesSwept);
                    if (swept == kSweptContact) ++bs.sweptContacts;
                }
            }
            mBlockOffset[b] = n;
        }
    });
    std::size_t found = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t n = mBlockOffset[b];
        mBlockOffset[b] = std::uint32_t(found);
        found += n;
    }
    const std::size_t kept = s.maxContacts ? std::min(found, s.maxContacts) : found;
    out.overflow = found - kept;
    // Within the capacity reserved by the owner (ContactBuffer::reserve): no allocation.
    out.kind.resize(kept);
    out.vertices.resize(kept);
    out.weights.resize(kept);
    out.point.resize(kept);
    out.normal.resize(kept);
    out.phi.resize(kept);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b) {
            std::size_t c = mBlockOffset[b];
            for (std::size_t i = b * kCompactBlock, end = std::min(items, i + kCompactBlock); i < end && c < kept; ++i) {
                if (!isContact(i)) continue;
                if (i < nv) {
                    out.kind[c] = ContactKind::Vertex;
                    out.vertices[c] = {std::uint32_t(i), 0u, 0u};
                    out.weights[c] = {1.f, 0.f, 0.f};
                    out.point[c] = x[i];
                    out.normal[c] = mVertexGrad[i] / length(mVertexGrad[i]);
                    out.phi[c] = mVertexPhi[i];
                } else {
                    const std::size_t e = i - nv;
                    const ClosestPoint& hit = mElementHit[e];
                    if (e < ne) {
                        const Edge& ed = edges[e];
                        out.kind[c] = ContactKind::Edge;
                        out.vertices[c] = {ed[0], ed[1], 0u};
                        out.weights[c] = {hit.w[0], hit.w[1], 0.f};
                    } else {
                        const Tri& t = tris[e - ne];
                        out.kind[c] = ContactKind::Face;
                        out.vertices[c] = {t[0], t[1], t[2]};
                        out.weights[c] = {hit.w[0], hit.w[1], hit.w[2]};
                    }
                    out.point[c] = hit.point;
                    out.normal[c] = hit.gradient / length(hit.gradient);
                    out.phi[c] = hit.phi;
                }
                ++c;
            }
        }
    });
    // Counts, from the blocks': found contacts per kind cut to the kept ones (the buffer is
    // ordered by kind), searched, culled and swept elements.
    ContactDetectStats& st = out.stats;
    for (std::size_t b = 0; b < blocks; ++b) {
        const ContactDetectStats& bs = mBlockStats[b];
        st.vertexContacts += bs.vertexContacts;
        st.edgeContacts += bs.edgeContacts;
        st.faceContacts += bs.faceContacts;
        st.edgesSearched += bs.edgesSearched;
        st.edgesCulled += bs.edgesCulled;
        st.facesSearched += bs.facesSearched;
        st.facesCulled += bs.facesCulled;
        st.elementsHeldClear += bs.elementsHeldClear;
        st.searchesReused += bs.searchesReused;
        st.verticesHeld += bs.verticesHeld;
        st.edgesSwept += bs.edgesSwept;
        st.facesSwept += bs.facesSwept;
        st.sweptContacts += bs.sweptContacts;
    }
    st.vertexContacts = std::min(st.vertexContacts, kept);
    st.edgeContacts = std::min(st.edgeContacts, kept - st.vertexContacts);
    st.faceContacts = kept - st.vertexContacts - st.edgeContacts;
}

} // namespace sdfcloth
