#include <sdfcloth/sim/pins.h>
#include <sdfcloth/util/errors.h>

#include <string>

namespace sdfcloth {
namespace {

class PinEffect final : public Effect {
public:
    PinEffect(std::vector<std::uint32_t> vertices, std::vector<Vec3f> rest, std::optional<RigidTrack> track)
        : mVertices(std::move(vertices)), mRest(std::move(rest)), mTrack(std::move(track))
    {
    }
    std::string name() const override { return mTrack ? "kinematic_pins" : "pins"; }
    std::string describe() const override
    {
        std::string d = name() + ": " + std::to_string(mVertices.size()) + " vertices";
        if (mTrack) d += ", " + std::to_string(mTrack->keys().size()) + " keys";
        return d;
    }
    unsigned phases() const override { return Constraints; }
    void project(const ClothModel&, ClothState& s, const SubstepContext& ctx) override
    {
        // Placing pinned vertices in the constraint phase makes v = (x - xPrev) / h their
        // true kinematic velocity, which friction and other constraints then see.
        if (!mTrack) {
            for (std::size_t i = 0; i < mVertices.size(); ++i) s.x[mVertices[i]] = mRest[i];
        } else {
            const RigidTransform xf = mTrack->at(ctx.time);
            for (std::size_t i = 0; i < mVertices.size(); ++i) s.x[mVertices[i]] = xf.apply(mRest[i]);
        }
    }

private:
    std::vector<std::uint32_t> mVertices;
    std::vector<Vec3f> mRest;
    std::optional<RigidTrack> mTrack;
};

} // namespace

std::unique_ptr<Effect> makePinEffect(ClothModel& model, std::vector<std::uint32_t> vertices,
                                      std::optional<RigidTrack> track)
{
    if (vertices.empty()) throw ValueError("pins: no vertices");
    std::vector<Vec3f> rest;
    rest.reserve(vertices.size());
    for (std::uint32_t v : vertices) {
        if (v >= model.vertexCount()) {
            throw ValueError("pins: vertex " + std::to_string(v) + " out of range (" +
                             std::to_string(model.vertexCount()) + " vertices)");
        }
        model.invMass[v] = 0.f;
        rest.push_back(model.rest.positions[v]);
    }
    return std::make_unique<PinEffect>(std::move(vertices), std::move(rest), std::move(track));
}

} // namespace sdfcloth
