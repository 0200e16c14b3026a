#include <sdfcloth/sim/penetration.h>

#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>
#include <vector>

namespace sdfcloth {
namespace {

struct Partial {
    float maxPen = 0.f;
    double sumPen = 0.0;
};

} // namespace

PenetrationStats measurePenetration(const Sdf& sdf, const ClothModel& model, const ClothState& state,
                                    int samplesPerEdge)
{
    if (samplesPerEdge < 1)
        throw ValueError("measurePenetration: samplesPerEdge must be >= 1, got " + std::to_string(samplesPerEdge));
    const auto& tris = model.rest.triangles;
    const std::size_t nv = model.vertexCount();
    if (state.x.size() != nv)
        throw ValueError("measurePenetration: state has " + std::to_string(state.x.size()) +
                         " positions, the model " + std::to_string(nv) + " vertices");
    const int n = samplesPerEdge;
    const std::size_t perTri = std::size_t(n + 1) * std::size_t(n + 2) / 2;

    PenetrationStats out;
    // Vertices: fixed-size blocks, each reduced serially, blocks combined in index order.
    constexpr std::size_t kBlock = 256;
    {
        const std::size_t blocks = (nv + kBlock - 1) / kBlock;
        std::vector<float> blockMax(blocks, 0.f);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t b = r.begin(); b != r.end(); ++b) {
                float m = 0.f;
                const std::size_t end = std::min(nv, (b + 1) * kBlock);
                for (std::size_t v = b * kBlock; v < end; ++v) m = std::max(m, -sdf.wsValue(state.x[v]));
                blockMax[b] = m;
            }
        });
        for (float m : blockMax) out.maxVertexPenetration = std::max(out.maxVertexPenetration, m);
    }
    // Triangles: the same fixed blocks (the partition never depends on the thread count).
    const std::size_t nt = tris.size();
    const std::size_t blocks = (nt + kBlock - 1) / kBlock;
    std::vector<Partial> partial(blocks);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b) {
            Partial p;
            const std::size_t end = std::min(nt, (b + 1) * kBlock);
            for (std::size_t t = b * kBlock; t < end; ++t) {
                const Vec3f a = state.x[tris[t][0]], e1 = state.x[tris[t][1]] - a, e2 = state.x[tris[t][2]] - a;
                for (int i = 0; i <= n; ++i) {
                    for (int j = 0; i + j <= n; ++j) {
                        const float u = float(i) / float(n), w = float(j) / float(n);
                        const float pen = std::max(0.f, -sdf.wsValue(a + e1 * u + e2 * w));
                        p.maxPen = std::max(p.maxPen, pen);
                        p.sumPen += pen;
                    }
                }
            }
            partial[b] = p;
        }
    });
    double sum = 0.0;
    for (const Partial& p : partial) {
        out.maxPenetration = std::max(out.maxPenetration, p.maxPen);
        sum += p.sumPen;
    }
    out.maxPenetration = std::max(out.maxPenetration, out.maxVertexPenetration);
    out.samples = nt * perTri;
    out.meanPenetration = out.samples ? float(sum / double(out.samples)) : 0.f;
    return out;
}

} // namespace sdfcloth
