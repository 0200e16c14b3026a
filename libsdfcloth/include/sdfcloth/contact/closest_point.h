// The point of smallest phi on a cloth triangle or edge (Macklin et al. 2020, "Local
// Optimization for Robust Signed Distance Field Collision"; method.md section 1), and the
// bounding sphere that culls elements far from the solid.
//
// Stateless functions: positions and an Sdf (or a reader of one, whose caches change but not
// the answers) in, a point and its barycentric weights out. All
// positions are in the Sdf's own frame (for a moving collider the caller transforms the
// element into the collider's frame first).
#pragma once

#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/vec.h>

namespace sdfcloth {

enum class ContactOptimizer {
    /// Projected gradient descent over the element (eq. 1): p <- Proj(p - alpha * L * n),
    /// n = grad phi / |grad phi|, L the element's longest edge; the step is halved whenever it
    /// does not lower phi, so phi never rises from one iterate to the next.
    ProjectedGradient,
    /// Frank-Wolfe: move towards the corner that minimises the linearised phi
    /// (grad phi . x_i), with a halving line search on the step towards it.
    FrankWolfe,
};

/// "pgd", "frank-wolfe".
const char* toString(ContactOptimizer o);

struct ClosestPointSettings {
    ContactOptimizer optimizer = ContactOptimizer::ProjectedGradient;
    /// Iterations at most (>= 0; 0 returns the best starting point). Paper default 20.
    int iterations = 20;
    /// alpha of eq. 1, dimensionless: the first trial step is alpha times the element's longest
    /// edge (> 0; the paper's alpha = 1 with a normalised gradient).
    float stepSize = 1.f;
    /// Stop when the largest change of a barycentric weight in an iteration is below this
    /// (>= 0; dimensionless).
    float tolerance = 1e-4f;

    /// The first field out of its range, keyed as scene files name them ("iterations",
    /// "step_size", "tolerance"); none when all are in range.
    SettingCheck check() const;
};

/// Result of a search. Weights are barycentric: w[i] >= 0, sum 1 (for an edge w[2] = 0).
struct ClosestPoint {
    float w[3] = {1.f, 0.f, 0.f};
    Vec3f point{};       ///< sum w_i x_i, in the Sdf's frame
    float phi = 0.f;     ///< phi(point), m
    Vec3f gradient{};    ///< grad phi(point) as the Sdf returns it (not normalised)
    int iterations = 0;  ///< iterations run (<= settings.iterations)
};

/// phi and grad phi at an element's corners (x0, x1[, x2]) as the Sdf gives them, for a
/// caller that has them already (a batch wsSample gives the bits of wsValueAndGradient): the
/// searches below then take them instead of querying the corners again. Same results.
struct CornerSamples {
    float phi[3] = {0.f, 0.f, 0.f};
    Vec3f grad[3]{};
};

/// Smallest phi over triangle (x0, x1, x2). Starts from the best of the warm start (if given),
/// the centroid and the three corners (when all of them see a zero gradient, as beyond a grid's
/// narrow band, from the lowest point of an 8-per-side barycentric lattice that sees one), then
/// runs settings.optimizer. Deterministic: the same inputs give the same bits.
/// warmStart (3 barycentric weights, optional): where an earlier search on this element ended
/// (ClosestPoint::w). A cloth moves little between two detections, so the search goes on from
/// there and a few iterations a detection add up to many over a contact's life: a tip under a
/// face is found once and then followed. Weights that are not a valid barycentric point (< 0,
/// non-finite, sum not 1) are ignored. A degenerate (zero-area) triangle is searched as its
/// longest edge, without the warm start. corners (optional): see CornerSamples.
ClosestPoint closestPointOnTriangle(const Sdf& sdf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2,
                                    const ClosestPointSettings& settings = {}, const float* warmStart = nullptr,
                                    const CornerSamples* corners = nullptr);

/// Smallest phi over segment (x0, x1) (the 1-D case of eq. 1); starts from the best of the warm
/// start (2 weights, optional; see closestPointOnTriangle), the midpoint and the two ends (or
/// of 9 points along it when those see no gradient). w[2] is 0.
ClosestPoint closestPointOnEdge(const Sdf& sdf, const Vec3f& x0, const Vec3f& x1,
                                const ClosestPointSettings& settings = {}, const float* warmStart = nullptr,
                                const CornerSamples* corners = nullptr);

/// The same searches through a reader (Sdf::reader()): a search's iterates lie close
/// together, so a grid's reader skips most tree descents; one reader serves a whole block of
/// searches on one thread. Same bits as the Sdf overloads (which forward each query).
ClosestPoint closestPointOnTriangle(SdfReader& sdf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2,
                                    const ClosestPointSettings& settings = {}, const float* warmStart = nullptr,
                                    const CornerSamples* corners = nullptr);
ClosestPoint closestPointOnEdge(SdfReader& sdf, const Vec3f& x0, const Vec3f& x1,
                                const ClosestPointSettings& settings = {}, const float* warmStart = nullptr,
                                const CornerSamples* corners = nullptr);

/// Euclidean projection of p onto triangle (x0, x1, x2): its barycentric weights (w >= 0, sum 1).
void projectOntoTriangle(const Vec3f& p, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2, float w[3]);

/// A sphere that contains the whole element: centre at the centroid, radius the largest
/// centroid-to-corner distance. (A sphere at the centroid with the circumradius need not
/// contain the triangle: a right or mildly obtuse one pokes out at a corner, and contacts near
/// that corner would be culled.)
struct BoundingSphere {
    Vec3f center{};
    float radius = 0.f; ///< m
};
BoundingSphere boundingSphere(const Vec3f& x0, const Vec3f& x1, const Vec3f& x2);
BoundingSphere boundingSphere(const Vec3f& x0, const Vec3f& x1);

/// Culling test (method.md section 1): an element cannot touch the thickness shell when
/// phi(center) > gradientBound * radius + thickness, because phi changes by at most
/// gradientBound * radius over the sphere (Sdf::gradientBound(): 1 for exact distances,
/// sqrt(3) for an interpolated grid). `phiAtCenter` is phi(sphere.center). A grid's phi clamped
/// at the band edge still culls correctly: the clamped value is below the interpolant's own
/// continuation, never above it.
inline bool canCull(float phiAtCenter, const BoundingSphere& sphere, float thickness, float gradientBound = 1.f)
{
    return phiAtCenter > gradientBound * sphere.radius + thickness;
}

} // namespace sdfcloth
