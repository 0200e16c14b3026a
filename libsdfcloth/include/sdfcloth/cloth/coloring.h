// Graph colouring of constraints, so that each colour's constraints share no vertex and can be
// projected in parallel with a result independent of thread count and scheduling.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sdfcloth {

/// Constraint indices grouped by colour: colour c holds order[offsets[c] .. offsets[c + 1]),
/// in increasing constraint index.
struct Coloring {
    std::vector<std::uint32_t> order;
    std::vector<std::uint32_t> offsets; ///< colorCount() + 1 entries
    std::size_t colorCount() const { return offsets.empty() ? 0 : offsets.size() - 1; }
};

/// Greedy colouring in constraint order (each takes the smallest colour none of its vertices
/// has yet): deterministic, and close to the minimum for cloth (about 2x the largest vertex
/// valence for edges). vertices: (count, verticesPerConstraint) vertex indices, row-major, each
/// < vertexCount. Throws ValueError on an index out of range.
Coloring colorConstraints(const std::uint32_t* vertices, std::size_t count, int verticesPerConstraint,
                          std::size_t vertexCount);

} // namespace sdfcloth
