#include <sdfcloth/sim/pins.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <string>

namespace sdfcloth {
namespace {

/// A free vertex held within `limit` metres of pin `pin` (an index into the effect's vertices).
struct Tether {
    std::uint32_t vertex, pin;
    float limit;
};

/// For every vertex the edges connect to a pinned one: the nearest pinned vertex along the rest
/// mesh's edges (multi-source Dijkstra, ties to the lower pin index, so the result depends only
/// on the model) and (1 + kTetherSlack) times that path length.
std::vector<Tether> buildTethers(const ClothModel& model, const std::vector<std::uint32_t>& pins)
{
    const std::size_t n = model.vertexCount();
    std::vector<std::uint32_t> start(n + 1, 0), adj;
    for (const Edge& e : model.edges) ++start[e[0] + 1], ++start[e[1] + 1];
    for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    adj.resize(start[n]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const Edge& e : model.edges) adj[fill[e[0]]++] = e[1], adj[fill[e[1]]++] = e[0];

    constexpr std::uint32_t kNone = 0xffffffffu;
    std::vector<double> dist(n, INFINITY);
    std::vector<std::uint32_t> from(n, kNone);
    using Item = std::pair<double, std::uint32_t>; // (distance, vertex)
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    for (std::uint32_t k = 0; k < pins.size(); ++k) {
        if (from[pins[k]] != kNone) continue;
        dist[pins[k]] = 0.0;
        from[pins[k]] = k;
        queue.push({0.0, pins[k]});
    }
    const auto& p = model.rest.positions;
    while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        if (d > dist[v]) continue;
        for (std::uint32_t a = start[v]; a != start[v + 1]; ++a) {
            const std::uint32_t u = adj[a];
            const double du = d + double(length(p[u] - p[v]));
            if (du < dist[u] || (du == dist[u] && from[v] < from[u])) {
                dist[u] = du;
                from[u] = from[v];
                queue.push({du, u});
            }
        }
    }
    std::vector<Tether> out;
    for (std::uint32_t i = 0; i < n; ++i)
        if (from[i] != kNone && dist[i] > 0.0)
            out.push_back({i, from[i], float(dist[i] * (1.0 + double(kTetherSlack)))});
    return out;
}

class PinEffect final : public Effect {
public:
    PinEffect(std::vector<std::uint32_t> vertices, std::vector<Vec3f> rest, std::optional<RigidTrack> track,
              std::vector<Tether> tethers)
        : mVertices(std::move(vertices)), mRest(std::move(rest)), mTrack(std::move(track)),
          mTethers(std::move(tethers))
    {
    }
    std::string name() const override { return mTrack ? "kinematic_pins" : "pins"; }
    std::string describe() const override
    {
        std::string d = name() + ": " + std::to_string(mVertices.size()) + " vertices";
        if (mTrack) d += ", " + std::to_string(mTrack->keys().size()) + " keys";
        if (mTethers.empty()) return d;
        char buf[64];
        std::snprintf(buf, sizeof buf, ", %zu tethers (slack %g)", mTethers.size(), double(kTetherSlack));
        return d + buf;
    }
    unsigned phases() const override { return Constraints; }
    void project(const ClothModel& m, ClothState& s, const SubstepContext& ctx) override
    {
        // Placing pinned vertices in the constraint phase makes v = (x - xPrev) / h their
        // true kinematic velocity, which friction and other constraints then see.
        if (!mTrack) {
            for (std::size_t i = 0; i < mVertices.size(); ++i) s.x[mVertices[i]] = mRest[i];
        } else {
            const RigidTransform xf = mTrack->at(ctx.time);
            for (std::size_t i = 0; i < mVertices.size(); ++i) s.x[mVertices[i]] = xf.apply(mRest[i]);
        }
        // Tethers: each writes only its own free vertex and reads a pinned one, which nothing
        // moves here, so any split of the range gives the same bits.
        Vec3f* x = s.x.data();
        const float* w = m.invMass.data();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mTethers.size(), 2048),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t k = r.begin(); k != r.end(); ++k) {
                                  const Tether& t = mTethers[k];
                                  if (w[t.vertex] == 0.f) continue; // held by something else
                                  const Vec3f anchor = x[mVertices[t.pin]];
                                  const Vec3f d = x[t.vertex] - anchor;
                                  const float len = length(d);
                                  if (len > t.limit && std::isfinite(len)) x[t.vertex] = anchor + d * (t.limit / len);
                              }
                          });
    }

private:
    std::vector<std::uint32_t> mVertices;
    std::vector<Vec3f> mRest;
    std::optional<RigidTrack> mTrack;
    std::vector<Tether> mTethers; // in vertex order
};

} // namespace

std::unique_ptr<Effect> makePinEffect(ClothModel& model, std::vector<std::uint32_t> vertices,
                                      std::optional<RigidTrack> track, bool tethers)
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
    std::vector<Tether> held = tethers ? buildTethers(model, vertices) : std::vector<Tether>{};
    return std::make_unique<PinEffect>(std::move(vertices), std::move(rest), std::move(track), std::move(held));
}

} // namespace sdfcloth
