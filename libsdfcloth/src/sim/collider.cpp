#include <sdfcloth/sim/collider.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace sdfcloth {
namespace {

class VertexColliderEffect final : public Effect {
public:
    VertexColliderEffect(std::size_t n, SdfPtr sdf, ColliderSettings s)
        : mSdf(std::move(sdf)), mS(std::move(s)), mLocal(n), mPhi(n), mGrad(n), mDepth(n, 0.f), mNormal(n)
    {
    }
    std::string name() const override { return "collider"; }
    std::string describe() const override
    {
        char buf[128];
        std::snprintf(buf, sizeof buf, "collider '%s': vertex contacts, thickness %g m, friction %g%s", mS.label.c_str(),
                      mS.thickness, mS.friction, mS.motion ? ", keyframed motion" : "");
        return buf + std::string(" [") + mSdf->describe() + "]";
    }
    unsigned phases() const override { return Constraints | Velocities; }

    void project(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        const std::size_t n = s.x.size();
        const RigidTransform xf = mS.motion ? mS.motion->at(ctx.time) : RigidTransform{};
        const auto range = tbb::blocked_range<std::size_t>(0, n, 2048);
        tbb::parallel_for(range, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) mLocal[i] = xf.applyInverse(s.x[i]);
        });
        mSdf->wsSample(mLocal.data(), n, mPhi.data(), mGrad.data());
        const float thickness = mS.thickness;
        tbb::parallel_for(range, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                mDepth[i] = 0.f;
                if (m.invMass[i] == 0.f || !(mPhi[i] < thickness)) continue;
                const float g = length(mGrad[i]);
                if (!(g > 1e-6f)) continue; // saturated: no direction to push along
                const Vec3f nw = xf.rotate(mGrad[i] / g);
                const float d = thickness - mPhi[i];
                s.x[i] += nw * d;
                mDepth[i] = d;
                mNormal[i] = nw;
            }
        });
    }

    void solveVelocities(const ClothModel&, ClothState& s, const SubstepContext& ctx) override
    {
        if (!(mS.friction > 0.f)) return;
        const bool moving = mS.motion.has_value();
        const RigidTransform now = moving ? mS.motion->at(ctx.time) : RigidTransform{};
        const RigidTransform before = moving ? mS.motion->at(ctx.time - ctx.h) : RigidTransform{};
        const float invH = 1.f / ctx.h;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.x.size(), 2048), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                if (mDepth[i] == 0.f) continue;
                // The collider's velocity at the contact: where its surface point was h ago.
                const Vec3f vc = moving ? (s.x[i] - before.apply(now.applyInverse(s.x[i]))) * invH : Vec3f{};
                const Vec3f rel = s.v[i] - vc;
                const Vec3f nrm = mNormal[i];
                const Vec3f vt = rel - nrm * dot(rel, nrm);
                const float vtLen = length(vt);
                if (!(vtLen > 0.f)) continue;
                const float limit = mS.friction * mDepth[i] * invH; // Coulomb: |dv_t| <= mu |dv_n|
                s.v[i] -= vtLen <= limit ? vt : vt * (limit / vtLen);
            }
        });
    }

private:
    SdfPtr mSdf;
    ColliderSettings mS;
    std::vector<Vec3f> mLocal;
    std::vector<float> mPhi;
    std::vector<Vec3f> mGrad;
    std::vector<float> mDepth;  ///< push depth this substep, 0: no contact
    std::vector<Vec3f> mNormal; ///< world contact normal where mDepth > 0
};

} // namespace

std::unique_ptr<Effect> makeVertexColliderEffect(const ClothModel& model, SdfPtr sdf, const ColliderSettings& s)
{
    if (!sdf) throw ValueError("collider: null sdf");
    if (!(s.thickness >= 0.f) || !std::isfinite(s.thickness)) throw ValueError("collider: thickness must be >= 0 m");
    if (!(s.friction >= 0.f) || !std::isfinite(s.friction)) throw ValueError("collider: friction must be >= 0");
    return std::make_unique<VertexColliderEffect>(model.vertexCount(), std::move(sdf), s);
}

} // namespace sdfcloth
