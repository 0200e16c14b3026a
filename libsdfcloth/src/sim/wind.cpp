#include <sdfcloth/sim/wind.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace sdfcloth {
namespace {

class WindEffect final : public Effect {
public:
    WindEffect(const ClothModel& model, const Vec3f& wind, float drag, float lift, float rho)
        : mWind(wind), mDrag(drag), mLift(lift), mRho(rho), mVertexCount(model.vertexCount()),
          mTriangles(model.rest.triangles)
    {
        const std::size_t nv = mVertexCount, nt = mTriangles.size();
        // Vertex -> triangles, CSR. Triangles are appended in increasing index order, so each
        // vertex's list is sorted and the gather sums in a fixed order.
        mStart.assign(nv + 1, 0);
        for (const Tri& t : mTriangles)
            for (std::uint32_t v : t) {
                if (v >= nv) throw ValueError("wind: triangle index out of range of the model's vertices");
                ++mStart[v + 1];
            }
        for (std::size_t i = 0; i < nv; ++i) mStart[i + 1] += mStart[i];
        mAdj.resize(mStart[nv]);
        std::vector<std::uint32_t> fill(mStart.begin(), mStart.end() - 1);
        for (std::size_t k = 0; k < nt; ++k)
            for (std::uint32_t v : mTriangles[k]) mAdj[fill[v]++] = std::uint32_t(k);
        mForce.assign(nt, Vec3f{});
    }

    std::string name() const override { return "wind"; }
    std::string describe() const override
    {
        char buf[192];
        std::snprintf(buf, sizeof buf, "wind: velocity (%g, %g, %g) m/s, drag %g, lift %g, air density %g kg/m^3",
                      mWind.x, mWind.y, mWind.z, mDrag, mLift, mRho);
        return buf;
    }
    unsigned phases() const override { return Forces; }

    void applyForces(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        if (s.x.size() != mVertexCount || s.v.size() != mVertexCount || m.invMass.size() != mVertexCount)
            throw ValueError("wind: state or model does not match the effect's vertex count");
        const float halfRho = 0.5f * mRho;
        const float third = 1.f / 3.f;
        // 1. One force per triangle (a third of it, what each corner gets).
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mTriangles.size(), 1024),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t k = r.begin(); k != r.end(); ++k)
                                  mForce[k] = triangleForce(s, mTriangles[k], halfRho) * third;
                          });
        // 2. Gather per vertex in the fixed (sorted) order of the adjacency table.
        const float h = ctx.h;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mVertexCount, 2048),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i) {
                                  const float w = m.invMass[i];
                                  if (!(w > 0.f)) continue;
                                  Vec3f f{};
                                  for (std::uint32_t a = mStart[i]; a != mStart[i + 1]; ++a) f += mForce[mAdj[a]];
                                  s.v[i] += f * (h * w);
                              }
                          });
    }

private:
    Vec3f triangleForce(const ClothState& s, const Tri& t, float halfRho) const
    {
        const Vec3f& x0 = s.x[t[0]];
        const Vec3f c = cross(s.x[t[1]] - x0, s.x[t[2]] - x0);
        const float c2 = lengthSq(c);
        if (!(c2 > 0.f) || !std::isfinite(c2)) return {};
        const float cl = std::sqrt(c2);
        const float area = 0.5f * cl;
        const Vec3f n = c / cl;
        const Vec3f u = mWind - (s.v[t[0]] + s.v[t[1]] + s.v[t[2]]) * (1.f / 3.f);
        const float un = dot(u, n);
        Vec3f f = n * (halfRho * mDrag * area * std::fabs(un) * un);
        if (mLift > 0.f) {
            const float ul = length(u);
            if (ul > 0.f && std::isfinite(ul)) {
                const Vec3f ns = un >= 0.f ? n : -n;
                const Vec3f uh = u / ul;
                const Vec3f dir = ns - uh * dot(ns, uh); // perpendicular to u, |dir| = sin(t)
                f += dir * (halfRho * mLift * area * ul * std::fabs(un));
            }
        }
        return f;
    }

    Vec3f mWind;
    float mDrag, mLift, mRho;
    std::size_t mVertexCount;
    std::vector<Tri> mTriangles;
    std::vector<std::uint32_t> mStart, mAdj; // CSR vertex -> triangles, sorted
    std::vector<Vec3f> mForce;               // (T) a third of each triangle's force, N
};

} // namespace

std::unique_ptr<Effect> makeWindEffect(const ClothModel& model, Vec3f windVelocity, float drag, float lift,
                                       float airDensity)
{
    if (!isFinite(windVelocity)) throw ValueError("wind: velocity must be finite");
    if (!(drag >= 0.f) || !std::isfinite(drag)) throw ValueError("wind: drag coefficient must be >= 0 and finite");
    if (!(lift >= 0.f) || !std::isfinite(lift)) throw ValueError("wind: lift coefficient must be >= 0 and finite");
    if (!(airDensity > 0.f) || !std::isfinite(airDensity))
        throw ValueError("wind: air density must be > 0 kg/m^3 and finite");
    return std::make_unique<WindEffect>(model, windVelocity, drag, lift, airDensity);
}

} // namespace sdfcloth
