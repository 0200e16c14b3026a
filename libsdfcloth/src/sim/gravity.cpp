#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdio>

namespace sdfcloth {
namespace {

class GravityEffect final : public Effect {
public:
    explicit GravityEffect(const Vec3f& g) : mG(g) {}
    std::string name() const override { return "gravity"; }
    std::string describe() const override
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "gravity: acceleration (%g, %g, %g) m/s^2", mG.x, mG.y, mG.z);
        return buf;
    }
    unsigned phases() const override { return Forces; }
    void applyForces(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        const Vec3f dv = mG * ctx.h;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.v.size(), 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                  if (m.invMass[i] > 0.f) s.v[i] += dv;
                          });
    }

private:
    Vec3f mG;
};

} // namespace

std::unique_ptr<Effect> makeGravityEffect(const Vec3f& acceleration)
{
    if (!isFinite(acceleration)) throw ValueError("gravity: acceleration must be finite");
    return std::make_unique<GravityEffect>(acceleration);
}

} // namespace sdfcloth
