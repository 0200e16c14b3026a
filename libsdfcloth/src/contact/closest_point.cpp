#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>

namespace sdfcloth {

SettingCheck ClosestPointSettings::check() const
{
    if (iterations < 0) return SettingIssue{"iterations", "must be >= 0, got " + std::to_string(iterations)};
    return firstIssue({checkPositive("step_size", stepSize), checkNonNegative("tolerance", tolerance)});
}

namespace {

/// A trial step below this fraction of the longest edge cannot move the point measurably in
/// float: the line search gives up there (about 20 halvings of a step of one edge).
constexpr float kMinStepFraction = 1e-6f;
/// Halvings per iteration at most, so that even NaN steps end the search.
constexpr int kMaxHalvings = 40;
/// Halvings tried along the bundle direction of projectedGradient before the plain gradient.
constexpr int kBundleHalvings = 4;
/// An accepted PGD step is doubled for the next iteration (capped at this many times
/// alpha * L): with a normalised gradient the step must shrink near a minimum, and must be
/// able to grow again when a halving was only needed locally (or when the gradient is nearly
/// normal to the element, so that a step of one edge moves the projection very little).
constexpr float kMaxStepGrowth = 1024.f;
/// |cross(e1, e2)| <= this * L^2: the third corner lies within this * L of the longest edge, so
/// searching that edge instead changes phi by at most as much (|grad phi| <= 1).
constexpr float kDegenerateArea = 1e-6f;

struct Dvec {
    double x, y, z;
};
Dvec toD(const Vec3f& v) { return {v.x, v.y, v.z}; }
Dvec sub(const Dvec& a, const Dvec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dotD(const Dvec& a, const Dvec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Dvec crossD(const Dvec& a, const Dvec& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
/// num / den clamped to [0, 1]; 0 when den is not positive (a zero-length edge).
double ratio01(double num, double den) { return den > 0.0 ? std::min(1.0, std::max(0.0, num / den)) : 0.0; }

/// Closest point of segment (a, b) to p as the weight t of b, and its squared distance.
double segmentProjection(const Dvec& p, const Dvec& a, const Dvec& b, double* t)
{
    const Dvec ab = sub(b, a);
    *t = ratio01(dotD(sub(p, a), ab), dotD(ab, ab));
    const Dvec q{a.x + *t * ab.x - p.x, a.y + *t * ab.y - p.y, a.z + *t * ab.z - p.z};
    return dotD(q, q);
}

/// A triangle or a segment: its corners, the longest edge L, and the projection onto it.
template <int N>
struct Element {
    Vec3f x[N];
    float longest = 0.f;
    /// Unit normal of a triangle, unit axis of an edge.
    Vec3f axis{};

    Vec3f point(const float* w) const
    {
        Vec3f p = x[0] * w[0];
        for (int i = 1; i < N; ++i) p += x[i] * w[i];
        return p;
    }
    void project(const Vec3f& q, float* w) const;
    /// The part of v along the element (in its plane, or along its axis).
    Vec3f tangent(const Vec3f& v) const;
};

template <>
void Element<3>::project(const Vec3f& q, float* w) const
{
    projectOntoTriangle(q, x[0], x[1], x[2], w);
}
template <>
Vec3f Element<3>::tangent(const Vec3f& v) const
{
    return v - axis * dot(v, axis);
}
template <>
Vec3f Element<2>::tangent(const Vec3f& v) const
{
    return axis * dot(v, axis);
}
template <>
void Element<2>::project(const Vec3f& q, float* w) const
{
    // In float: a segment has no cancellation like the triangle's interior weights.
    const Vec3f e = x[1] - x[0];
    const float ee = dot(e, e);
    const float t = ee > 0.f ? std::min(1.f, std::max(0.f, dot(q - x[0], e) / ee)) : 0.f;
    w[0] = 1.f - t;
    w[1] = t;
}

/// The search state: weights, point, phi and gradient there.
template <int N>
struct Iterate {
    float w[N];
    Vec3f p;
    float phi;
    Vec3f grad;
};

template <typename Q, int N>
void evaluate(Q& sdf, const Element<N>& e, Iterate<N>* it)
{
    it->p = e.point(it->w);
    it->phi = sdf.wsValueAndGradient(it->p, &it->grad);
}

template <int N>
float maxWeightChange(const float* a, const float* b)
{
    float m = 0.f;
    for (int i = 0; i < N; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
    return m;
}

/// Best of the centroid, the warm start (which wins a tie with it: the point the last search
/// settled on stays where nothing is lower) and the corners (which win no tie).
template <typename Q, int N>
Iterate<N> bestStart(Q& sdf, const Element<N>& e, const float* warm, const CornerSamples* corners)
{
    Iterate<N> best;
    for (int i = 0; i < N; ++i) best.w[i] = 1.f / N;
    evaluate(sdf, e, &best);
    if (warm) {
        Iterate<N> it;
        for (int i = 0; i < N; ++i) it.w[i] = warm[i];
        evaluate(sdf, e, &it);
        if (it.phi <= best.phi) best = it;
    }
    for (int c = 0; c < N; ++c) {
        Iterate<N> it;
        for (int i = 0; i < N; ++i) it.w[i] = i == c ? 1.f : 0.f;
        if (corners) {
            it.p = e.point(it.w);
            it.phi = corners->phi[c];
            it.grad = corners->grad[c];
        } else {
            evaluate(sdf, e, &it);
        }
        if (it.phi < best.phi) best = it;
    }
    return best;
}

/// A gradient that gives no direction: the far field of a saturated grid (exactly zero), or
/// anything non-finite.
bool noDirection(const Vec3f& g)
{
    const float l2 = lengthSq(g);
    return !(l2 > 0.f) || !std::isfinite(l2);
}

/// Eq. 1 with a halving line search: phi never rises, and a step that cannot lower phi even at
/// kMinStepFraction * L means a (local) minimum; so does one that moves no weight by the
/// tolerance and does not lower phi (the search would end by the tolerance after any shorter
/// step, which could lower phi by at most that move times |grad phi|).
///
/// Two additions keep normalised-gradient steps from stalling where phi is not smooth (a
/// box's medial planes inside the solid, the sharp valley next to an edge or corner outside):
/// - step length: the step carries over between iterations; a step accepted at its first
///   trial is doubled while phi keeps falling (so one over-cautious halving costs one
///   iteration, not many), and it is halved when phi rises along the move at the new point
///   (the move passed the minimum on its line, as in a valley);
/// - direction: once the gradient's component along the element has flipped (a kink was
///   crossed), the gradient from the other side is remembered, and while the two still
///   oppose each other the step goes along the smallest-norm combination of the two. That
///   lowers both sides of the kink at once and slides along it (a two-element bundle); plain
///   gradient steps zig-zag across the kink with ever shorter steps and stop short of the
///   minimum. Should that direction find no decrease, the plain gradient is tried.
template <typename Q, int N>
void projectedGradient(Q& sdf, const Element<N>& e, const ClosestPointSettings& s, Iterate<N>* cur,
                       int* iterations)
{
    const float maxStep = s.stepSize * e.longest;
    const float minStep = kMinStepFraction * e.longest;
    const float stepCap = kMaxStepGrowth * maxStep;
    float step = maxStep;
    Vec3f prevTangent{}, partner{};
    bool havePrev = false, havePartner = false;
    for (int k = 0; k < s.iterations; ++k) {
        if (noDirection(cur->grad)) return;
        ++*iterations;
        const Vec3f n = normalizedOrZero(cur->grad);
        const Vec3f tn = e.tangent(n);
        if (havePrev && dot(tn, prevTangent) < 0.f) partner = prevTangent, havePartner = true;
        Vec3f dirs[2] = {n, n};
        int ndirs = 1;
        if (havePartner && dot(tn, partner) < 0.f) {
            const Vec3f d = partner - tn;
            const float dd = dot(d, d);
            const float lambda = dd > 0.f ? std::min(1.f, std::max(0.f, -dot(tn, d) / dd)) : 0.f;
            const Vec3f m = tn + d * lambda;
            if (lengthSq(m) > 1e-4f) dirs[0] = normalizedOrZero(m), ndirs = 2;
        }
        bool accepted = false, usedBundle = false;
        float dw = 0.f;
        const float step0 = step;
        const Iterate<N> old = *cur;
        for (int di = 0; di < ndirs && !accepted; ++di) {
            step = step0;
            // A remembered gradient can be stale (the kink left behind, or a boundary of the
            // element that made the tangents flip): the bundle gets a few halvings only.
            const int halvings = di + 1 < ndirs ? kBundleHalvings : kMaxHalvings;
            for (int h = 0; h < halvings && step >= minStep; ++h, step *= 0.5f) {
                Iterate<N> trial;
                e.project(old.p - dirs[di] * step, trial.w);
                dw = maxWeightChange<N>(trial.w, old.w);
                // Proj(p - s n) = p for one s > 0 means -n lies in the normal cone at p, so for
                // every s: p is stationary. (A small but nonzero move is not: a longer step
                // may still lower phi, so only an accepted step is tested against the
                // tolerance.)
                if (dw == 0.f) {
                    if (di + 1 < ndirs) break; // the bundle direction is blocked; try the gradient
                    return;
                }
                evaluate(sdf, e, &trial);
                if (!(trial.phi < cur->phi)) {
                    // No weight moved by the tolerance and phi did not fall: a shorter step
                    // would end the search by the tolerance anyway (below), so it ends here.
                    if (dw < s.tolerance && di + 1 == ndirs) return;
                    continue;
                }
                *cur = trial;
                accepted = true;
                usedBundle = di + 1 < ndirs;
                // Accepted at once: the step may have been too short; extend while phi falls.
                for (int x = 0; h == 0 && x < kMaxHalvings && 2.f * step <= stepCap; ++x) {
                    Iterate<N> longer;
                    e.project(old.p - dirs[di] * (2.f * step), longer.w);
                    const float dwl = maxWeightChange<N>(longer.w, old.w);
                    if (dwl == dw) break; // clamped by the projection: nothing further that way
                    evaluate(sdf, e, &longer);
                    if (!(longer.phi < cur->phi)) break;
                    *cur = longer;
                    step *= 2.f;
                    dw = dwl;
                }
                break;
            }
        }
        if (!accepted || dw < s.tolerance) return; // the step got tiny, or the weights settled
        if (!usedBundle) havePartner = false;
        if (dot(cur->grad, cur->p - old.p) > 0.f) step *= 0.5f;
        prevTangent = tn;
        havePrev = true;
    }
}

/// Frank-Wolfe: the linear minimisation oracle over a simplex is the corner with the smallest
/// grad . x_i; the step towards it starts at gamma = 1 and is halved until phi decreases.
template <typename Q, int N>
void frankWolfe(Q& sdf, const Element<N>& e, const ClosestPointSettings& s, Iterate<N>* cur,
                int* iterations)
{
    for (int k = 0; k < s.iterations; ++k) {
        if (noDirection(cur->grad)) return;
        ++*iterations;
        int best = 0;
        float bestDot = dot(cur->grad, e.x[0]);
        for (int i = 1; i < N; ++i) {
            const float d = dot(cur->grad, e.x[i]);
            if (d < bestDot) { bestDot = d, best = i; }
        }
        // The duality gap grad . (p - x_s) <= 0: no corner is downhill, p is stationary.
        if (!(dot(cur->grad, cur->p) > bestDot)) return;
        const float dist = length(e.x[best] - cur->p);
        const float minStep = kMinStepFraction * e.longest;
        bool accepted = false;
        float dw = 0.f, gamma = 1.f;
        for (int h = 0; h < kMaxHalvings && gamma * dist >= minStep; ++h, gamma *= 0.5f) {
            Iterate<N> trial;
            for (int i = 0; i < N; ++i) trial.w[i] = (1.f - gamma) * cur->w[i] + (i == best ? gamma : 0.f);
            dw = maxWeightChange<N>(trial.w, cur->w);
            if (dw == 0.f) return; // gamma below float resolution of the weights
            evaluate(sdf, e, &trial);
            if (!(trial.phi < cur->phi)) continue;
            *cur = trial;
            accepted = true;
            break;
        }
        if (!accepted || dw < s.tolerance) return;
    }
}

/// Subdivisions per side of the lattice scanned when every start sees a flat field.
constexpr int kFlatLattice = 8;

/// When the centroid and the corners all lie where a grid is saturated (beyond its narrow
/// band: phi clamped, gradient exactly zero), the search has no direction to go although a
/// thin solid may cross the element between them (a rod under a coarse cloth). Then scan a
/// barycentric lattice for the lowest point that sees a gradient, and start there.
template <typename Q, int N>
void restartOffFlat(Q& sdf, const Element<N>& e, Iterate<N>* it)
{
    if (lengthSq(it->grad) > 0.f) return;
    Iterate<N> best = *it, trial;
    bool found = false;
    for (int i = 0; i <= kFlatLattice; ++i) {
        for (int j = 0; j <= (N == 3 ? kFlatLattice - i : 0); ++j) {
            if (N == 3) {
                trial.w[0] = float(kFlatLattice - i - j) / kFlatLattice;
                trial.w[1] = float(i) / kFlatLattice;
                trial.w[N - 1] = float(j) / kFlatLattice;
            } else {
                trial.w[0] = float(kFlatLattice - i) / kFlatLattice;
                trial.w[N - 1] = float(i) / kFlatLattice;
            }
            evaluate(sdf, e, &trial);
            if (!(lengthSq(trial.grad) > 0.f)) continue;
            if (!found || trial.phi < best.phi) best = trial;
            found = true;
        }
    }
    if (found) *it = best;
}

/// Weights usable as a start: finite, >= 0, summing to 1 within float round-off. Not
/// renormalised: both optimizers' weights come from a projection or a convex combination with
/// a corner, which pulls the sum back towards 1, so round-off does not build up over a
/// contact's life.
template <int N>
bool validWeights(const float* w)
{
    float sum = 0.f;
    for (int i = 0; i < N; ++i) {
        if (!(w[i] >= 0.f && w[i] <= 1.f)) return false;
        sum += w[i];
    }
    return std::fabs(sum - 1.f) <= 1e-4f;
}

template <typename Q, int N>
ClosestPoint search(Q& sdf, const Element<N>& e, const ClosestPointSettings& s, const float* warm,
                    const CornerSamples* corners)
{
    Iterate<N> it = bestStart(sdf, e, warm && validWeights<N>(warm) ? warm : nullptr, corners);
    restartOffFlat(sdf, e, &it);
    ClosestPoint r;
    if (e.longest > 0.f && std::isfinite(e.longest)) {
        if (s.optimizer == ContactOptimizer::FrankWolfe)
            frankWolfe(sdf, e, s, &it, &r.iterations);
        else
            projectedGradient(sdf, e, s, &it, &r.iterations);
    }
    for (int i = 0; i < 3; ++i) r.w[i] = i < N ? it.w[i] : 0.f;
    r.point = it.p;
    r.phi = it.phi;
    r.gradient = it.grad;
    return r;
}

} // namespace

const char* toString(ContactOptimizer o)
{
    switch (o) {
    case ContactOptimizer::ProjectedGradient: return "pgd";
    case ContactOptimizer::FrankWolfe: return "frank-wolfe";
    }
    return "unknown";
}

// Ericson, "Real-Time Collision Detection" 5.1.5 (Voronoi regions of the corners and edges),
// in double: the interior weights of a sliver come from nearly cancelling products, which in
// float lose all their digits once the triangle is thinner than about 1e-3 of its length. The
// interior weights are ratios of sub-triangle areas (cross products), which lose less than
// Ericson's dot-product form; a zero-area triangle falls back to the nearest of its edges.
void projectOntoTriangle(const Vec3f& pf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2, float w[3])
{
    const Dvec p = toD(pf), a = toD(x0), b = toD(x1), c = toD(x2);
    const Dvec ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
    auto set = [&](double u, double v, double t) {
        w[0] = static_cast<float>(u);
        w[1] = static_cast<float>(v);
        w[2] = static_cast<float>(t);
    };
    const double d1 = dotD(ab, ap), d2 = dotD(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return set(1, 0, 0);
    const Dvec bp = sub(p, b);
    const double d3 = dotD(ab, bp), d4 = dotD(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return set(0, 1, 0);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        const double v = ratio01(d1, d1 - d3);
        return set(1 - v, v, 0);
    }
    const Dvec cp = sub(p, c);
    const double d5 = dotD(ab, cp), d6 = dotD(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return set(0, 0, 1);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        const double t = ratio01(d2, d2 - d6);
        return set(1 - t, 0, t);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
        const double t = ratio01(d4 - d3, (d4 - d3) + (d5 - d6));
        return set(0, 1 - t, t);
    }
    // Inside the face: the weights are the sub-triangle areas over the whole (the components
    // of p along the normal drop out of the dot products with n).
    const Dvec n = crossD(ab, ac);
    const double nn = dotD(n, n);
    double u = dotD(crossD(sub(b, p), sub(c, p)), n), v = dotD(crossD(ap, ac), n), t = dotD(crossD(ab, ap), n);
    u = std::max(0.0, u), v = std::max(0.0, v), t = std::max(0.0, t);
    const double sum = u + v + t;
    if (nn > 0.0 && sum > 0.0 && std::isfinite(sum)) return set(u / sum, v / sum, t / sum);
    // Zero area (collinear corners): the nearest point of the three edges.
    double tab, tac, tbc;
    const double dab = segmentProjection(p, a, b, &tab), dac = segmentProjection(p, a, c, &tac),
                 dbc = segmentProjection(p, b, c, &tbc);
    if (dab <= dac && dab <= dbc) return set(1 - tab, tab, 0);
    if (dac <= dbc) return set(1 - tac, 0, tac);
    set(0, 1 - tbc, tbc);
}

// The searches, over Q = const Sdf (each query a virtual call on the shape) or SdfReader (a
// grid's reader keeps its leaf between the iterates): the same arithmetic either way.
namespace {

template <typename Q>
ClosestPoint edgeSearch(Q& sdf, const Vec3f& x0, const Vec3f& x1, const ClosestPointSettings& settings,
                        const float* warmStart, const CornerSamples* corners)
{
    Element<2> e{{x0, x1}, length(x1 - x0), normalizedOrZero(x1 - x0)};
    return search(sdf, e, settings, warmStart, corners);
}

template <typename Q>
ClosestPoint triangleSearch(Q& sdf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2,
                            const ClosestPointSettings& settings, const float* warmStart,
                            const CornerSamples* corners)
{
    const Vec3f x[3] = {x0, x1, x2};
    // Edge i is opposite corner i: (1,2), (2,0), (0,1).
    const float len[3] = {length(x2 - x1), length(x0 - x2), length(x1 - x0)};
    int li = 0;
    for (int i = 1; i < 3; ++i)
        if (len[i] > len[li]) li = i;
    const float L = len[li];
    const float area2 = length(cross(x1 - x0, x2 - x0));
    if (!(area2 > kDegenerateArea * L * L)) {
        // Degenerate: the longest edge covers the whole element (up to kDegenerateArea * L).
        const int a = (li + 1) % 3, b = (li + 2) % 3;
        // (A warm start's weights on the triangle do not map onto the edge: none is used.)
        CornerSamples ends;
        if (corners) {
            ends.phi[0] = corners->phi[a], ends.grad[0] = corners->grad[a];
            ends.phi[1] = corners->phi[b], ends.grad[1] = corners->grad[b];
        }
        const ClosestPoint ep = edgeSearch(sdf, x[a], x[b], settings, nullptr, corners ? &ends : nullptr);
        ClosestPoint r = ep;
        r.w[0] = r.w[1] = r.w[2] = 0.f;
        r.w[a] = ep.w[0];
        r.w[b] = ep.w[1];
        return r;
    }
    Element<3> e{{x0, x1, x2}, L, normalizedOrZero(cross(x1 - x0, x2 - x0))};
    return search(sdf, e, settings, warmStart, corners);
}

} // namespace

ClosestPoint closestPointOnEdge(const Sdf& sdf, const Vec3f& x0, const Vec3f& x1, const ClosestPointSettings& settings,
                                const float* warmStart, const CornerSamples* corners)
{
    return edgeSearch(sdf, x0, x1, settings, warmStart, corners);
}
ClosestPoint closestPointOnEdge(SdfReader& sdf, const Vec3f& x0, const Vec3f& x1, const ClosestPointSettings& settings,
                                const float* warmStart, const CornerSamples* corners)
{
    return edgeSearch(sdf, x0, x1, settings, warmStart, corners);
}
ClosestPoint closestPointOnTriangle(const Sdf& sdf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2,
                                    const ClosestPointSettings& settings, const float* warmStart, const CornerSamples* corners)
{
    return triangleSearch(sdf, x0, x1, x2, settings, warmStart, corners);
}
ClosestPoint closestPointOnTriangle(SdfReader& sdf, const Vec3f& x0, const Vec3f& x1, const Vec3f& x2,
                                    const ClosestPointSettings& settings, const float* warmStart, const CornerSamples* corners)
{
    return triangleSearch(sdf, x0, x1, x2, settings, warmStart, corners);
}

BoundingSphere boundingSphere(const Vec3f& x0, const Vec3f& x1, const Vec3f& x2)
{
    BoundingSphere s;
    s.center = (x0 + x1 + x2) * (1.f / 3.f);
    const float r2 = std::max({lengthSq(x0 - s.center), lengthSq(x1 - s.center), lengthSq(x2 - s.center)});
    // One ulp of headroom: the centroid and the distances are rounded, the sphere must still
    // contain the corners.
    s.radius = std::nextafter(std::sqrt(r2), INFINITY);
    return s;
}

BoundingSphere boundingSphere(const Vec3f& x0, const Vec3f& x1)
{
    BoundingSphere s;
    s.center = (x0 + x1) * 0.5f;
    s.radius = std::nextafter(std::max(length(x0 - s.center), length(x1 - s.center)), INFINITY);
    return s;
}

} // namespace sdfcloth
