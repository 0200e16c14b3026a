// Greedy constraint colouring with a per-vertex bitmask of the colours its constraints took.
#include <sdfcloth/cloth/coloring.h>
#include <sdfcloth/util/errors.h>

#include <limits>
#include <string>

namespace sdfcloth {

Coloring colorConstraints(const std::uint32_t* vertices, std::size_t count, int verticesPerConstraint,
                          std::size_t vertexCount)
{
    if (verticesPerConstraint < 1)
        throw ValueError("colorConstraints: verticesPerConstraint must be >= 1, got " +
                         std::to_string(verticesPerConstraint));
    if (count > 0 && !vertices) throw ValueError("colorConstraints: null vertex array for " + std::to_string(count) +
                                                 " constraints");
    if (count > std::numeric_limits<std::uint32_t>::max())
        throw ValueError("colorConstraints: " + std::to_string(count) + " constraints exceed the 32-bit index range");
    const std::size_t k = std::size_t(verticesPerConstraint);
    for (std::size_t i = 0; i < count * k; ++i)
        if (vertices[i] >= vertexCount)
            throw ValueError("colorConstraints: constraint " + std::to_string(i / k) + " names vertex " +
                             std::to_string(vertices[i]) + ", but there are only " + std::to_string(vertexCount));

    // used[v * words + wd] bit b: vertex v is in a constraint of colour 64 * wd + b. One word
    // (64 colours) covers any cloth mesh; more are added, and the masks re-laid out, only when a
    // pathological input (a vertex in > 64 constraints) needs them.
    std::size_t words = 1;
    std::vector<std::uint64_t> used(vertexCount, 0);
    std::vector<std::uint32_t> color(count);
    std::uint32_t colorCount = 0;
    for (std::size_t c = 0; c < count; ++c) {
        const std::uint32_t* vs = vertices + c * k;
        std::size_t chosen = std::numeric_limits<std::size_t>::max();
        for (std::size_t wd = 0; wd < words && chosen == std::numeric_limits<std::size_t>::max(); ++wd) {
            std::uint64_t taken = 0;
            for (std::size_t j = 0; j < k; ++j) taken |= used[vs[j] * words + wd];
            if (~taken) {
                int bit = 0;
                while (taken & (std::uint64_t(1) << bit)) ++bit; // lowest free colour in this word
                chosen = wd * 64 + std::size_t(bit);
            }
        }
        if (chosen == std::numeric_limits<std::size_t>::max()) {
            // Every colour so far is taken at one of these vertices: open a new word.
            std::vector<std::uint64_t> grown(vertexCount * (words + 1), 0);
            for (std::size_t v = 0; v < vertexCount; ++v)
                for (std::size_t wd = 0; wd < words; ++wd) grown[v * (words + 1) + wd] = used[v * words + wd];
            used.swap(grown);
            chosen = words * 64;
            ++words;
        }
        const std::size_t wd = chosen / 64;
        const std::uint64_t bit = std::uint64_t(1) << (chosen % 64);
        for (std::size_t j = 0; j < k; ++j) used[vs[j] * words + wd] |= bit;
        color[c] = std::uint32_t(chosen);
        if (chosen + 1 > colorCount) colorCount = std::uint32_t(chosen + 1);
    }

    // Counting sort by colour; scanning constraints in order keeps each colour's list increasing.
    Coloring out;
    out.offsets.assign(std::size_t(colorCount) + 1, 0);
    for (std::uint32_t col : color) ++out.offsets[col + 1];
    for (std::size_t i = 1; i < out.offsets.size(); ++i) out.offsets[i] += out.offsets[i - 1];
    out.order.resize(count);
    std::vector<std::uint32_t> next(out.offsets.begin(), out.offsets.end() - 1);
    for (std::size_t c = 0; c < count; ++c) out.order[next[color[c]]++] = std::uint32_t(c);
    return out;
}

} // namespace sdfcloth
