#include <sdfcloth/sim/collider.h>

#include <sdfcloth/contact/sweep.h>
#include <sdfcloth/util/errors.h>

#include "util/bytes.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

namespace sdfcloth {
namespace {

/// Element contacts whose free (movable) corners carry less of the contact point than this
/// are skipped: eq. 4 would move those corners by up to 1 / weight.
constexpr float kMinFreeWeight = 0.25f;
/// A projected contact counts as on the shell when C <= this * thickness.
constexpr float kOnShell = 1e-4f;

/// What the collider asks its detector for: its own detection settings, with what the response
/// does not use turned off.
ContactDetectSettings detectSettings(const ColliderSettings& s)
{
    ContactDetectSettings d = s.detect;
    // Position projection only acts below the shell: speculative candidates would be wasted.
    // Only "split" uses candidates above the shell (the "velocity" response, like "pbd", acts
    // below it only).
    if (s.response != ContactResponse::Split) d.margin = 0.f;
    // Element sweeps run with the vertex sweep, before the position projection.
    if (s.response == ContactResponse::Velocity) d.continuous = false;
    return d;
}

/// Collider: detect contacts in the collider's frame, turn each into a change of the
/// contact point (a position change for "pbd" and the first half of "split", a velocity change
/// for "velocity" and the second half of "split"), spread it to the element's
/// vertices with eq. 4's scales, and average what each vertex receives from all its contacts
/// (Jacobi with constraint averaging: the vertices, edges and faces around one contact region
/// all ask for about the same change, and summing them would push several times too far).
/// Every array is sized once here; a step allocates nothing but, over a grid, the small
/// SdfReaders of its parallel blocks (one per block of elements or vertices searched).
class Collider final : public ColliderEffect {
public:
    Collider(const ClothModel& model, SdfPtr sdf, ColliderSettings s)
        : mSdf(std::move(sdf)), mS(std::move(s)), mDetector(model, detectSettings(mS)),
          mLocal(model.vertexCount()), mCount(model.vertexCount() + 1), mCursor(model.vertexCount())
    {
        const std::size_t nv = model.vertexCount();
        std::size_t cap = nv;
        if (mS.detect.set != ContactSet::Vertex) cap += model.edges.size();
        if (mS.detect.set == ContactSet::VertexEdgeFace) cap += model.rest.triangles.size();
        if (mS.detect.maxContacts) cap = std::min(cap, mS.detect.maxContacts);
        mBuffer.reserve(cap);
        mChange.resize(cap * 3);
        mEntry.resize(cap * 3);
        if (mS.response == ContactResponse::Velocity) mV0.resize(nv);
        // The depenetration cap acts on the position projection and the landing (not "velocity").
        mCapDepenetration = mS.response != ContactResponse::Velocity && std::isfinite(mS.maxDepenetrationSpeed);
        if (mCapDepenetration) mCapped.resize(cap);
        if (mDetector.settings().continuous && mS.detect.set != ContactSet::Vertex) mStart.resize(nv);
        if (mS.response == ContactResponse::Split) {
            mLandingSlot.resize(cap * 3);
            mFrictionSlot.resize(cap * 3);
            mProjected.resize(cap);
        }
    }

    std::string name() const override { return "collider"; }
    std::string describe() const override
    {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "collider '%s': %s contacts (%s, %d iterations%s), %s response, thickness %g m, friction "
                      "static %g / dynamic %g%s%s",
                      mS.label.c_str(), toString(mS.detect.set), toString(mS.detect.search.optimizer), mS.detect.search.iterations,
                      mS.detect.culling ? ", culling" : "", toString(mS.response), mS.detect.thickness, mS.staticFriction,
                      mS.dynamicFriction, marginText().c_str(),
                      mS.motion ? ", keyframed motion" : "");
        return buf + std::string(" [") + mSdf->describe() + "]";
    }
    unsigned phases() const override
    {
        switch (mS.response) {
        case ContactResponse::Pbd: return Constraints;
        case ContactResponse::Velocity: return Velocities;
        case ContactResponse::Split: break;
        }
        return Constraints | Velocities;
    }

    const Sdf& sdf() const override { return *mSdf; }
    const ColliderSettings& settings() const override { return mS; }
    RigidTransform transformAt(double t) const override { return mS.motion ? mS.motion->at(t) : RigidTransform{}; }
    void setSdf(SdfPtr sdf) override
    {
        if (!sdf) throw ValueError("collider '" + mS.label + "': setSdf: null sdf");
        mSdf = std::move(sdf);
        mDetector.fieldChanged();
        mFieldReplaced = true;
    }
    void appendMotionKey(const RigidKey& key) override
    {
        if (mS.motion) mS.motion->append(key);
        else mS.motion = RigidTrack({key});
    }
    ColliderStats stats() const override { return mStats; }

    // A collider keeps two things between steps: its stats (the run totals: overflowTotal
    // feeds metrics.csv's contact_overflow; and the last detection's figures) and the
    // detector's state (where each element's search ended, and culling's holds). The contact
    // buffer and the rest of the detector's scratch are rebuilt every substep before use.
    std::string saveState() const override
    {
        static_assert(std::is_trivially_copyable_v<ColliderStats>);
        ColliderStats st = mStats;
        st.detectSecondsTotal = st.respondSecondsTotal = 0.0; // timing differs run to run: keep checkpoints bitwise
        bytes::Writer w;
        w.pod(st);
        w.str(mDetector.saveState());
        w.pod(std::uint8_t(mFieldReplaced));
        return w.take();
    }
    void restoreState(const std::string& state) override
    {
        bytes::Reader r(state, "collider '" + mS.label + "' state");
        const ColliderStats st = r.pod<ColliderStats>();
        mDetector.restoreState(r.str());
        // The holds of a run whose host replaced the field are the replacement's, which a
        // checkpoint does not keep: the field the resumed run starts with must not adopt them.
        mFieldReplaced = r.pod<std::uint8_t>() != 0;
        r.finish();
        if (mFieldReplaced) mDetector.fieldChanged();
        const double detectS = mStats.detectSecondsTotal, respondS = mStats.respondSecondsTotal;
        mStats = st;
        mStats.detectSecondsTotal = detectS;
        mStats.respondSecondsTotal = respondS;
    }

    void project(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override { respond(m, s, ctx, true); }
    void solveVelocities(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        respond(m, s, ctx, false);
    }

private:
    void respond(const ClothModel& m, ClothState& s, const SubstepContext& ctx, bool positions)
    {
        using Clock = std::chrono::steady_clock;
        Clock::time_point t = Clock::now();
        // Stage times for `sdfcloth bench accuracy` (ColliderStats): two clock reads a stage.
        const auto lap = [&t](double& total) {
            const Clock::time_point now = Clock::now();
            total += std::chrono::duration<double>(now - t).count();
            t = now;
        };
        respondTimed(m, s, ctx, positions, [&] { lap(mStats.detectSecondsTotal); });
        lap(mStats.respondSecondsTotal);
    }

    template <class DetectDone>
    void respondTimed(const ClothModel& m, ClothState& s, const SubstepContext& ctx, bool positions, DetectDone detectDone)
    {
        const std::size_t nv = s.x.size();
        const bool moving = mS.motion.has_value();
        const RigidTransform now = transformAt(ctx.time);
        const RigidTransform before = moving ? transformAt(ctx.time - ctx.h) : RigidTransform{};
        // "split" detects once per substep, before projecting positions; its velocity pass
        // reuses those contacts (phi linearised at the projected positions).
        if (positions || mS.response == ContactResponse::Velocity) {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) mLocal[i] = now.applyInverse(s.x[i]);
            });
            if (positions && mS.detect.continuous) sweepVertices(m, s, now, before);
            const bool sweepElements = positions && !mStart.empty();
            if (sweepElements) {
                // Where each vertex was at the substep's start, in the collider's frame then:
                // the element sweeps run from there to the (vertex-swept) positions now.
                tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i) mStart[i] = before.applyInverse(s.xPrev[i]);
                });
            }
            mDetector.detect(m, *mSdf, mLocal.data(), mBuffer, sweepElements ? mStart.data() : nullptr);
            recordStats();
            if (!mProjected.empty()) std::fill(mProjected.begin(), mProjected.begin() + mBuffer.size(), std::uint8_t(0));
            detectDone();
        }
        const ContactBuffer& b = mBuffer;
        const std::size_t nc = b.size();
        if (nc == 0) return;

        // Gauss-Seidel over the kinds, Jacobi within one: vertex contacts act first, then
        // edge contacts see the state the vertices left, then faces. So an edge or face
        // contact only adds what its vertices did not already do (on a plane: nothing), and
        // the changes that are averaged at a vertex come from like contacts.
        if (mS.response == ContactResponse::Velocity) std::copy(s.v.begin(), s.v.end(), mV0.begin());
        std::size_t begin = 0;
        while (begin < nc) {
            std::size_t end = begin;
            while (end < nc && b.kind[end] == b.kind[begin]) ++end;
            respondRange(m, s, ctx, positions, begin, end, now, before);
            begin = end;
        }
    }

    /// What the responses of one substep share: the state, the substep and the collider's
    /// frame now and at the substep's start.
    struct Pass {
        const ClothModel& m;
        ClothState& s;
        float h;
        const RigidTransform& now;
        const RigidTransform& before;
        bool moving;
        Friction friction;
    };

    /// A contact as every response sees it: its vertices and weights, eq. 4's scales, the
    /// normal in world space and C = phi - its shell at the detection (edge and face contacts
    /// keep a shell thinner by the slack: ContactDetectSettings::elementSlack).
    struct Contact {
        const std::array<std::uint32_t, 3>* vi;
        const float* w;
        int count;
        float scale[3];
        Vec3f n;
        float C;
    };

    /// Contact c as the responses see it; false where it can move no free vertex.
    bool contactAt(const Pass& p, std::size_t c, Contact* out) const
    {
        const ContactBuffer& b = mBuffer;
        out->count = b.vertexCount(c);
        out->vi = &b.vertices[c];
        out->w = b.weights[c].data();
        float im[3] = {0.f, 0.f, 0.f};
        for (int k = 0; k < out->count; ++k) im[k] = p.m.invMass[(*out->vi)[k]];
        if (!contactScales(out->w, im, out->count, out->scale)) return false;
        // Eq. 4 moves a free corner by 1 / (its weight) when the others are pinned: a
        // contact next to a pinned corner would fling its free neighbour. Where the
        // free corners carry little of the point, the pinned ones hold it instead.
        float freeWeight = 0.f;
        for (int k = 0; k < out->count; ++k) freeWeight += im[k] > 0.f ? out->w[k] : 0.f;
        if (freeWeight < kMinFreeWeight) return false;
        out->n = p.now.rotate(b.normal[c]);
        const float thickness = mS.detect.thickness;
        out->C = b.phi[c] - (b.kind[c] == ContactKind::Vertex ? thickness : thickness * (1.f - mS.detect.elementSlack));
        return true;
    }

    /// C linearised along the detection's normal (eq. 2) at where the contact point is now:
    /// earlier passes may have moved it.
    float cNow(const Pass& p, std::size_t c, const Contact& k) const
    {
        const ContactBuffer& b = mBuffer;
        return k.C + dot(b.normal[c], p.now.applyInverse(pointValue(p.s.x, *k.vi, k.w, k.count)) - b.point[c]);
    }

    /// Runs change(c, contact, &d) over contacts [begin, end) in parallel and spreads each
    /// point change d it returns (true) to the contact's vertex slots (mChange[3c + k], eq. 4's
    /// scales); slots of contacts that change nothing are zero.
    template <class F>
    void forEachContact(const Pass& p, std::size_t begin, std::size_t end, F&& change)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 256), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t c = r.begin(); c != r.end(); ++c) {
                Vec3f* out = &mChange[3 * c];
                out[0] = out[1] = out[2] = Vec3f{};
                if (mCapDepenetration) mCapped[c] = 0;
                Contact k;
                if (!contactAt(p, c, &k)) continue;
                Vec3f d;
                if (!change(c, k, &d)) continue;
                for (int i = 0; i < k.count; ++i) out[i] = d * k.scale[i];
            }
        });
    }

    /// "pbd", and the projection half of "split": positions projected with eq. 4 onto the
    /// shell, with position-level friction; recovery from deep inside capped.
    void projectRange(const Pass& p, std::size_t begin, std::size_t end)
    {
        const bool split = mS.response == ContactResponse::Split;
        forEachContact(p, begin, end, [&](std::size_t c, const Contact& k, Vec3f* d) {
            float C = cNow(p, c, k);
            if (!(C < 0.f)) return false;
            if (split) mProjected[c] = 1;
            // Recovery from deep inside, not a landing: the push may move the point out at
            // the cap speed at most (what it already moved out this substep counts).
            float allowed = 0.f;
            if (depenetrationLimit(p.s, *k.vi, k.w, k.count, c, k.n, p.h, p.now, p.before, &allowed) && -C > allowed) {
                mCapped[c] = 1;
                C = -allowed;
                if (!(C < 0.f)) return false;
            }
            *d = pbdPointCorrection(C, k.n) +
                 positionFriction(p.s, *k.vi, k.w, k.count, k.n, -C, p.now, p.before, p.moving, p.friction);
            return true;
        });
    }

    /// "velocity": eq. 4's correction over h added to the velocities, with velocity friction.
    void velocityRange(const Pass& p, std::size_t begin, std::size_t end)
    {
        forEachContact(p, begin, end, [&](std::size_t c, const Contact& k, Vec3f* d) {
            // What earlier passes added to the point's velocity moves it by h times that.
            const Vec3f vp = pointValue(p.s.v, *k.vi, k.w, k.count);
            const float C = k.C + p.h * dot(k.n, vp - pointValue(mV0, *k.vi, k.w, k.count));
            if (!(C < 0.f)) return false;
            *d = velocityPointChange(C, k.n, p.h);
            const Vec3f vs = p.moving ? surfaceVelocity(p.now.apply(mBuffer.point[c]), p.now, p.before, p.h) : Vec3f{};
            const Vec3f rel = vp - vs;
            *d += frictionChange(rel - k.n * dot(rel, k.n), -C / p.h, p.friction);
            return true;
        });
    }

    /// The velocity half of "split": eq. 5 at the projected positions (C is what the
    /// projection, and the constraints after it, left), its landing part kept per slot
    /// (mLandingSlot) for scatterMean to apply as the position change it stands for.
    void splitVelocityRange(const Pass& p, std::size_t begin, std::size_t end)
    {
        forEachContact(p, begin, end, [&](std::size_t c, const Contact& k, Vec3f* d) {
            const float C = cNow(p, c, k);
            const Vec3f vp = pointValue(p.s.v, *k.vi, k.w, k.count);
            const Vec3f vs = p.moving ? surfaceVelocity(p.now.apply(mBuffer.point[c]), p.now, p.before, p.h) : Vec3f{};
            bool applied = false;
            Vec3f landing, slip;
            // Projected this substep and still on or in the shell: the normal velocity
            // there is the projection's. A contact that other contacts' projections
            // lifted clear of the shell (C > 0) is free to fall back onto it.
            // "On the shell" up to the round-off the projection leaves (its sign is
            // a coin toss, and a point a hair above would keep the projection's jitter).
            const bool projected = mProjected[c] && C <= kOnShell * mS.detect.thickness;
            *d = splitPointChange(vp, k.n, C, p.h, vs, p.friction, &applied, &landing, projected, &slip);
            if (!applied) return false;
            // The landing of a point inside since the substep's start is recovery too:
            // capped the same way (the rest stays for the next substeps).
            float allowed = 0.f;
            const float lift = dot(landing, k.n) * p.h;
            if (depenetrationLimit(p.s, *k.vi, k.w, k.count, c, k.n, p.h, p.now, p.before, &allowed) && lift > allowed) {
                mCapped[c] = 1;
                const Vec3f cut = k.n * ((lift - allowed) / p.h);
                landing -= cut;
                *d -= cut;
            }
            for (int i = 0; i < k.count; ++i) {
                mLandingSlot[3 * c + i] = landing * k.scale[i];
                mFrictionSlot[3 * c + i] = slip * k.scale[i];
            }
            return true;
        });
    }

    /// One Jacobi pass over contacts [begin, end) of the buffer: the response's changes, then
    /// each vertex takes the mean of what its contacts gave it.
    void respondRange(const ClothModel& m, ClothState& s, const SubstepContext& ctx, bool positions,
                      std::size_t begin, std::size_t end, const RigidTransform& now, const RigidTransform& before)
    {
        const Pass p{m, s, ctx.h, now, before, mS.motion.has_value(), Friction{mS.staticFriction, mS.dynamicFriction}};
        if (positions) projectRange(p, begin, end);
        else if (mS.response == ContactResponse::Velocity) velocityRange(p, begin, end);
        else splitVelocityRange(p, begin, end);
        scatterMean(p, begin, end, positions);
    }

    /// Each vertex takes the mean of the changes (mChange) contacts [begin, end) gave it: to
    /// its position (the projection) or velocity; with the split response's velocity pass,
    /// the mean landing part too, as a position change.
    void scatterMean(const Pass& p, std::size_t begin, std::size_t end, bool positions)
    {
        const ContactBuffer& b = mBuffer;
        ClothState& s = p.s;
        const std::size_t nv = s.x.size();
        const float h = p.h;
        const bool splitVelocity = mS.response == ContactResponse::Split && !positions;
        // Vertex -> (contact, slot) lists in contact order (a counting sort; serial, so the
        // order and therefore the sums below are the same at any thread count).
        std::fill(mCount.begin(), mCount.end(), 0u);
        for (std::size_t c = begin; c < end; ++c)
            for (int k = 0, count = b.vertexCount(c); k < count; ++k)
                if (mChange[3 * c + k] != Vec3f{}) ++mCount[b.vertices[c][k] + 1];
        for (std::size_t i = 0; i < nv; ++i) mCount[i + 1] += mCount[i];
        if (mCount[nv] == 0) return;
        if (mCapDepenetration)
            for (std::size_t c = begin; c < end; ++c) mStats.depenetrationCappedTotal += mCapped[c];
        std::copy(mCount.begin(), mCount.end() - 1, mCursor.begin());
        for (std::size_t c = begin; c < end; ++c)
            for (int k = 0, count = b.vertexCount(c); k < count; ++k)
                if (mChange[3 * c + k] != Vec3f{}) mEntry[mCursor[b.vertices[c][k]]++] = std::uint32_t(3 * c + k);
        std::vector<Vec3f>& target = positions ? s.x : s.v;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const std::uint32_t lo = mCount[i], hi = mCount[i + 1];
                if (lo == hi) continue;
                Vec3f sum = mChange[mEntry[lo]];
                for (std::uint32_t j = lo + 1; j < hi; ++j) sum += mChange[mEntry[j]];
                target[i] += hi - lo == 1 ? sum : sum / float(hi - lo);
                if (splitVelocity) {
                    // The landing part of eq. 5 (max(0, -C/h) n) only carries a point that
                    // is still below the shell onto it over the next position update; kept
                    // as velocity it would launch the point off the surface once there. It
                    // is applied as the position change it stands for, now: the same
                    // trajectory, and the state's velocity stays the cloth's real motion.
                    // The friction part acts on this substep's motion too (splitPointChange):
                    // the position moves by it times h, the velocity keeps it.
                    Vec3f lift = mLandingSlot[mEntry[lo]], slip = mFrictionSlot[mEntry[lo]];
                    for (std::uint32_t j = lo + 1; j < hi; ++j) {
                        lift += mLandingSlot[mEntry[j]];
                        slip += mFrictionSlot[mEntry[j]];
                    }
                    if (hi - lo > 1) {
                        lift = lift / float(hi - lo);
                        slip = slip / float(hi - lo);
                    }
                    s.v[i] -= lift;
                    s.x[i] += (lift + slip) * h;
                }
            }
        });
    }

    /// The depenetration cap (ColliderSettings::maxDepenetrationSpeed): for a contact whose
    /// point was deeper than the thickness inside the solid at the substep's start (phi there linearised from the
    /// detection along its normal: exact on a plane, no second query), the most the point may
    /// still move out along n this substep, m: cap * h less what it already moved out since
    /// the start. False (no limit) for any other contact, or with the cap off.
    bool depenetrationLimit(const ClothState& s, const std::array<std::uint32_t, 3>& vi, const float* w, int count,
                            std::size_t c, const Vec3f& n, float h, const RigidTransform& now,
                            const RigidTransform& before, float* allowed) const
    {
        if (!mCapDepenetration) return false;
        const ContactBuffer& b = mBuffer;
        const Vec3f start = pointValue(s.xPrev, vi, w, count);
        if (!(b.phi[c] + dot(b.normal[c], before.applyInverse(start) - b.point[c]) < -mS.detect.thickness)) return false;
        // Motion relative to the surface (a moving collider carries its surface along).
        const Vec3f surfaceMove = now.apply(before.applyInverse(start)) - start;
        const float out = dot(n, pointValue(s.x, vi, w, count) - start - surfaceMove);
        *allowed = std::max(0.f, mS.maxDepenetrationSpeed * h - out);
        return true;
    }

    /// Continuous collision for fast vertices: a free vertex that moved more than the
    /// thickness this substep, from outside the shell, is swept from where it was (in the
    /// collider's frame at the substep's start) to where it is now by conservative advancement
    /// (each step advances by (phi - thickness) / (gradientBound * |motion|) of the motion, which
    /// cannot skip past phi = thickness); where it reaches the shell its motion along the normal
    /// stops there and the rest of its motion along the surface is kept, for the discrete
    /// contacts and friction to take over. A vertex at 30 m/s with 2 ms substeps moves 6 cm per
    /// substep and would otherwise pass through any solid thinner than that.
    void sweepVertices(const ClothModel& m, ClothState& s, const RigidTransform& now, const RigidTransform& before)
    {
        const float thickness = mS.detect.thickness;
        const float bound = mSdf->gradientBound();
        const Friction friction{mS.staticFriction, mS.dynamicFriction};
        const Sdf& sdf = *mSdf;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.x.size(), 2048), [&](const tbb::blocked_range<std::size_t>& r) {
            // One reader for the block, asked for by its first fast vertex, if the shape has
            // one (a grid keeps its leaf along a sweep); the Sdf itself otherwise.
            std::unique_ptr<SdfReader> reader;
            bool asked = false;
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                if (m.invMass[i] == 0.f) continue;
                const Vec3f a = before.applyInverse(s.xPrev[i]);
                const Vec3f motion = mLocal[i] - a;
                const float len = length(motion);
                if (!(len > thickness)) continue; // the discrete contacts see this one
                BBox3f path;
                path.expand(a), path.expand(mLocal[i]);
                if (sdf.wsBoxAbove(path, thickness)) continue; // nowhere near the shell on the way
                if (!asked) reader = sdf.reader(), asked = true;
                float t;
                Vec3f grad;
                const bool hit = reader ? sweepPointToShell(*reader, a, motion, len, thickness, bound, &t, &grad)
                                        : sweepPointToShell(sdf, a, motion, len, thickness, bound, &t, &grad);
                if (!hit) continue;
                // Stopped at the shell along the normal; the rest of the motion along the
                // surface is kept (a grazing or sliding vertex must not stick).
                const Vec3f p = a + motion * t;
                const Vec3f n = normalizedOrZero(grad);
                const Vec3f rest = motion * (1.f - t);
                const float restNormal = dot(rest, n);
                // The normal motion taken away is this contact's push depth: Coulomb friction
                // on the tangential rest, as the discrete contact would have applied it (in the
                // collider's frame, so relative to its surface).
                const Vec3f tangential = rest - n * restNormal;
                const float depth = restNormal < 0.f ? -restNormal : 0.f;
                mLocal[i] = p + tangential + frictionChange(tangential, depth, friction);
                s.x[i] = now.apply(mLocal[i]);
            }
        });
    }

    std::string marginText() const
    {
        if (!(mS.detect.margin > 0.f)) return "";
        char buf[48];
        std::snprintf(buf, sizeof buf, ", margin %g m", mS.detect.margin);
        return buf;
    }

    static Vec3f pointValue(const std::vector<Vec3f>& a, const std::array<std::uint32_t, 3>& vi, const float* w,
                            int count)
    {
        Vec3f p = a[vi[0]] * w[0];
        for (int k = 1; k < count; ++k) p += a[vi[k]] * w[k];
        return p;
    }

    static Vec3f surfaceVelocity(const Vec3f& pWorld, const RigidTransform& now, const RigidTransform& before, float h)
    {
        return (pWorld - before.apply(now.applyInverse(pWorld))) / h;
    }

    /// Position-level Coulomb friction (Macklin et al. 2014) for "pbd": the contact point's
    /// tangential motion over this substep relative to the collider's surface is removed when
    /// within mu_s * push depth (static), else shortened by mu_d * depth (dynamic). Velocity-level
    /// friction alone would let a resting contact creep by g h^2 sin(slope) per substep.
    static Vec3f positionFriction(const ClothState& s, const std::array<std::uint32_t, 3>& vi, const float* w,
                                  int count, const Vec3f& n, float depth, const RigidTransform& now,
                                  const RigidTransform& before, bool moving, const Friction& f)
    {
        if (!(f.staticCoefficient > 0.f) && !(f.dynamicCoefficient > 0.f)) return {};
        // The normal push does not change the tangential motion, so x before the push will do.
        const Vec3f p = pointValue(s.x, vi, w, count);
        const Vec3f surfaceMove = moving ? p - before.apply(now.applyInverse(p)) : Vec3f{};
        const Vec3f rel = p - pointValue(s.xPrev, vi, w, count) - surfaceMove;
        return frictionChange(rel - n * dot(rel, n), depth, f);
    }

    void recordStats()
    {
        const ContactBuffer& b = mBuffer;
        ColliderStats& st = mStats;
        st.detect = b.stats;
        st.overflow = b.overflow;
        st.overflowTotal += b.overflow;
        ++st.detections;
        float maxPen = 0.f;
        double sum = 0.0;
        std::size_t below = 0;
        const float elementThickness = mS.detect.thickness * (1.f - mS.detect.elementSlack);
        for (std::size_t c = 0; c < b.size(); ++c) {
            // Against the contact's own shell; candidates above it (margin) do not count.
            const float shell = b.kind[c] == ContactKind::Vertex ? mS.detect.thickness : elementThickness;
            const float pen = shell - b.phi[c];
            if (!(pen > 0.f)) continue;
            maxPen = std::max(maxPen, pen);
            sum += pen;
            ++below;
        }
        st.maxPenetration = maxPen;
        st.meanPenetration = below ? float(sum / double(below)) : 0.f;
    }

    SdfPtr mSdf;
    bool mFieldReplaced = false; // setSdf was called: the field is not the one built with
    ColliderSettings mS;
    ContactDetector mDetector;
    ContactBuffer mBuffer;
    ColliderStats mStats;
    std::vector<Vec3f> mLocal;            // (V) positions in the collider's frame
    std::vector<Vec3f> mStart;            // (V) substep-start positions, collider frame (element sweeps)
    std::vector<std::uint32_t> mCount;    // (V + 1) CSR offsets of each vertex's entries
    std::vector<std::uint32_t> mCursor;   // (V) fill positions
    std::vector<Vec3f> mChange;           // (3 * capacity) per contact slot
    std::vector<std::uint32_t> mEntry;    // (3 * capacity) contact slots grouped by vertex
    std::vector<Vec3f> mV0;               // (V) velocities before this response ("velocity")
    std::vector<Vec3f> mLandingSlot;      // (3 * capacity) landing part of each slot's change ("split")
    std::vector<Vec3f> mFrictionSlot;     // (3 * capacity) friction part of each slot's change ("split")
    bool mCapDepenetration = false;       // maxDepenetrationSpeed finite, response not "velocity"
    std::vector<std::uint8_t> mCapped;    // (capacity) contact's push or landing was capped
    std::vector<std::uint8_t> mProjected; // (capacity) contact projected this substep ("split")
};

} // namespace

SettingCheck ColliderSettings::check() const
{
    return firstIssue({detect.check(), checkNonNegative("static_friction", staticFriction),
                       checkNonNegative("dynamic_friction", dynamicFriction),
                       checkPositive("max_depenetration_speed", maxDepenetrationSpeed, true)});
}

void ColliderSettings::validate() const
{
    if (const SettingCheck i = check()) throw ValueError("collider: " + i->key + ": " + i->problem);
}

std::unique_ptr<ColliderEffect> makeColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& s)
{
    if (!sdf) throw ValueError("collider: null sdf");
    s.validate();
    return std::make_unique<Collider>(model, std::move(sdf), s);
}

std::unique_ptr<ColliderEffect> makeVertexColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& s)
{
    ColliderSettings v = s;
    v.detect.set = ContactSet::Vertex;
    v.response = ContactResponse::Pbd;
    return makeColliderEffect(model, std::move(sdf), v);
}

} // namespace sdfcloth
