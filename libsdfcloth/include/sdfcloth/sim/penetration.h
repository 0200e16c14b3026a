// True-surface penetration: how deep the solid of an Sdf reaches into the cloth's triangles,
// measured on a dense barycentric grid inside every triangle (not only at vertices). This is the
// number the contact thickness is meant to bound; vertex-only measures (ColliderStats,
// JitterMeter's max_penetration) miss a thin rod, a sharp edge or a cone tip between vertices.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sdf/sdf.h>

#include <cstddef>

namespace sdfcloth {

struct PenetrationStats {
    /// m, >= 0: max over every sample point (vertices, edge and face samples) of max(0, -phi).
    float maxPenetration = 0.f;
    /// m, >= 0: mean of max(0, -phi) over every sample point of every triangle (points shared by
    /// two triangles, vertices and edge samples, count once per triangle).
    float meanPenetration = 0.f;
    /// m, >= 0: max over the cloth's vertices only of max(0, -phi) (what a vertex measure sees).
    float maxVertexPenetration = 0.f;
    /// Sample points evaluated: triangles * (n + 1)(n + 2) / 2.
    std::size_t samples = 0;
};

/// Samples every triangle of `model` at positions `state.x` (in the Sdf's frame, m) at the
/// barycentric grid points (i / n, j / n, 1 - (i + j) / n), i + j <= n, and measures
/// max(0, -phi) there: phi < 0 is inside the solid, so this is the depth, in m, by which the
/// true surface of `sdf` reaches through the cloth surface (the contact thickness is not
/// subtracted). `samplesPerEdge` = n >= 1 (throws ValueError otherwise); n = 1 samples the
/// corners only. Pass the exact (analytic) Sdf to measure against the true surface.
/// Parallel over triangles (TBB) with a fixed-range ordered reduction: the same bits at any
/// thread count.
PenetrationStats measurePenetration(const Sdf& sdf, const ClothModel& model, const ClothState& state,
                                    int samplesPerEdge = 16);

} // namespace sdfcloth
