#include <sdfcloth/sim/tethers.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <string>
#include <vector>

namespace sdfcloth {

SettingCheck TetherSettings::check() const { return checkPositive("slack", slack); }

namespace {

/// A free vertex held within `limit` metres of vertex `anchor`.
struct Tether {
    std::uint32_t vertex, anchor;
    float limit;
};

/// For every free vertex the edges connect to a held one: the nearest held vertex along the
/// rest mesh's edges (multi-source Dijkstra; ties to the lower anchor index) and (1 + slack)
/// times that path length. In vertex order.
std::vector<Tether> buildTethers(const ClothModel& model, float slack)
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
    for (std::uint32_t v = 0; v < n; ++v) {
        if (model.invMass[v] != 0.f) continue;
        dist[v] = 0.0;
        from[v] = v;
        queue.push({0.0, v});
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
        if (from[i] != kNone && dist[i] > 0.0) out.push_back({i, from[i], float(dist[i] * (1.0 + double(slack)))});
    return out;
}

class TetherEffect final : public Effect {
public:
    TetherEffect(std::vector<Tether> tethers, float slack) : mTethers(std::move(tethers)), mSlack(slack) {}
    std::string name() const override { return "tethers"; }
    std::string describe() const override
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "tethers: %zu vertices to their nearest pin (slack %g)", mTethers.size(),
                      double(mSlack));
        return buf;
    }
    unsigned phases() const override { return Constraints; }
    void project(const ClothModel&, ClothState& s, const SubstepContext&) override
    {
        // Each tether writes only its own free vertex and reads a held one, which nothing
        // moves here, so any split of the range gives the same bits.
        Vec3f* x = s.x.data();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mTethers.size(), 2048),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t k = r.begin(); k != r.end(); ++k) {
                                  const Tether& t = mTethers[k];
                                  const Vec3f anchor = x[t.anchor];
                                  const Vec3f d = x[t.vertex] - anchor;
                                  const float len = length(d);
                                  if (len > t.limit && std::isfinite(len)) x[t.vertex] = anchor + d * (t.limit / len);
                              }
                          });
    }

private:
    std::vector<Tether> mTethers;
    float mSlack;
};

} // namespace

std::unique_ptr<Effect> makeTetherEffect(const ClothModel& model, const TetherSettings& settings)
{
    if (const SettingCheck issue = settings.check()) throw ValueError("tethers: " + issue->key + ": " + issue->problem);
    return std::make_unique<TetherEffect>(buildTethers(model, settings.slack), settings.slack);
}

} // namespace sdfcloth
