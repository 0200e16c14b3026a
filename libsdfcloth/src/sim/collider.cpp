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
        : mSdf(std::move(sdf)), mS(std::move(s)), mLocal(n), mPhi(n), mGrad(n)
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
    unsigned phases() const override { return Constraints; }

    void project(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        const std::size_t n = s.x.size();
        const bool moving = mS.motion.has_value();
        const RigidTransform now = moving ? mS.motion->at(ctx.time) : RigidTransform{};
        const RigidTransform before = moving ? mS.motion->at(ctx.time - ctx.h) : RigidTransform{};
        const auto range = tbb::blocked_range<std::size_t>(0, n, 2048);
        tbb::parallel_for(range, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) mLocal[i] = now.applyInverse(s.x[i]);
        });
        mSdf->wsSample(mLocal.data(), n, mPhi.data(), mGrad.data());
        const float thickness = mS.thickness, mu = mS.friction;
        tbb::parallel_for(range, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                if (m.invMass[i] == 0.f || !(mPhi[i] < thickness)) continue;
                const float g = length(mGrad[i]);
                if (!(g > 1e-6f)) continue; // saturated: no direction to push along
                const Vec3f nw = now.rotate(mGrad[i] / g);
                const float d = thickness - mPhi[i];
                s.x[i] += nw * d;
                if (!(mu > 0.f)) continue;
                // Coulomb friction at the position level (Macklin et al. 2014): the tangential
                // motion over this substep relative to the collider's surface is removed when
                // it is within mu * push depth (static), else shortened by that much (kinetic).
                // Velocity-level friction alone would let a resting vertex creep by g h^2 sin
                // per substep.
                const Vec3f surfaceMove = moving ? s.x[i] - before.apply(now.applyInverse(s.x[i])) : Vec3f{};
                const Vec3f rel = s.x[i] - s.xPrev[i] - surfaceMove;
                const Vec3f t = rel - nw * dot(rel, nw);
                const float tl = length(t);
                const float limit = mu * d;
                if (tl > 0.f) s.x[i] -= tl <= limit ? t : t * (limit / tl);
            }
        });
    }

private:
    SdfPtr mSdf;
    ColliderSettings mS;
    std::vector<Vec3f> mLocal;
    std::vector<float> mPhi;
    std::vector<Vec3f> mGrad;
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
