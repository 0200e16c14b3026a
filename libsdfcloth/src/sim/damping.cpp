#include <sdfcloth/sim/damping.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>

namespace sdfcloth {
namespace {

class DampingEffect final : public Effect {
public:
    explicit DampingEffect(float c) : mC(c) {}
    std::string name() const override { return "damping"; }
    std::string describe() const override
    {
        char buf[64];
        std::snprintf(buf, sizeof buf, "damping: coefficient %g 1/s", mC);
        return buf;
    }
    unsigned phases() const override { return Velocities; }
    void solveVelocities(const ClothModel&, ClothState& s, const SubstepContext& ctx) override
    {
        const float f = std::exp(-mC * ctx.h);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.v.size(), 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i) s.v[i] *= f;
                          });
    }

private:
    float mC;
};

} // namespace

std::unique_ptr<Effect> makeDampingEffect(float c)
{
    if (!(c >= 0.f) || !std::isfinite(c)) throw ValueError("damping: coefficient must be >= 0 1/s");
    return std::make_unique<DampingEffect>(c);
}

} // namespace sdfcloth
