#include <sdfcloth/sim/solver.h>
#include <sdfcloth/util/errors.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <sstream>

namespace sdfcloth {

Solver::Solver(ClothModel model, std::vector<std::unique_ptr<Effect>> effects, const SolverSettings& settings)
    : mModel(std::move(model)), mEffects(std::move(effects)), mSettings(settings)
{
    if (mSettings.substeps < 1) throw ValueError("solver: substeps must be >= 1");
    for (const auto& e : mEffects) {
        if (!e) throw ValueError("solver: null effect");
        const unsigned p = e->phases();
        if (p & Effect::Forces) mForces.push_back(e.get());
        if (p & Effect::Constraints) mConstraints.push_back(e.get());
        if (p & Effect::Velocities) mVelocities.push_back(e.get());
    }
}

void Solver::step(ClothState& s, float dt)
{
    if (!(dt > 0.f) || !std::isfinite(dt)) throw ValueError("solver: dt must be > 0 and finite");
    const std::size_t n = mModel.vertexCount();
    if (s.x.size() != n || s.v.size() != n || s.xPrev.size() != n) {
        throw ValueError("solver: state does not match the model's vertex count");
    }
    const int substeps = mSettings.substeps;
    const float h = dt / float(substeps);
    const float* invMass = mModel.invMass.data();
    const double t0 = s.time;
    const tbb::blocked_range<std::size_t> all(0, n, 2048);
    // One Gauss-Seidel pass over the constraints per substep is XPBD at small steps. At a long
    // substep it is not enough: a pass carries a pin's or a contact's grip only a few edges into
    // the cloth, while what gravity asks of it grows with h^2, so a cloth resting on a sphere
    // at one 40 ms substep stretched 17 times its length and the sphere came through it. The
    // phase is iterated instead, contacts included, so each pass sees the others' corrections.
    const int iterations = h > kMaxOneIterationSubstepS ? int(std::ceil(h / kMaxOneIterationSubstepS)) : 1;
    for (int k = 0; k < substeps; ++k) {
        SubstepContext ctx{h, t0 + double(h) * (k + 1), k, 0, iterations};
        for (Effect* e : mForces) e->applyForces(mModel, s, ctx);
        // Predict: free vertices move with their velocity; pinned/kinematic ones (w = 0) stay
        // until their effect places them.
        tbb::parallel_for(all, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                s.xPrev[i] = s.x[i];
                if (invMass[i] > 0.f) s.x[i] += s.v[i] * h;
            }
        });
        for (ctx.iteration = 0; ctx.iteration < iterations; ++ctx.iteration)
            for (Effect* e : mConstraints) e->project(mModel, s, ctx);
        ctx.iteration = 0;
        // v = (x - xPrev) / h, written as v += (x - xPredicted) / h for free vertices: the
        // same in exact arithmetic, but a vertex no constraint moved keeps its velocity to the
        // bit instead of losing ulp(x) / h to round-off every substep (at h = 1 ms and x ~ 1 m
        // that is 1e-4 m/s per substep). Placed (w = 0) vertices take their placement's speed.
        const float invH = 1.f / h;
        tbb::parallel_for(all, [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                if (invMass[i] > 0.f) s.v[i] += (s.x[i] - (s.xPrev[i] + s.v[i] * h)) * invH;
                else s.v[i] = (s.x[i] - s.xPrev[i]) * invH;
            }
        });
        for (Effect* e : mVelocities) e->solveVelocities(mModel, s, ctx);
    }
    s.time = t0 + double(dt);
}

std::string Solver::explain() const
{
    std::ostringstream out;
    out << "model: " << mModel.vertexCount() << " vertices, " << mModel.rest.triangles.size() << " triangles, "
        << mModel.edges.size() << " edges\n";
    if (mModel.degeneracies.any()) out << mModel.degeneracies.summary() << "\n";
    out << "step: " << mSettings.substeps << " substeps, " << mEffects.size() << " effects\n";
    int i = 1;
    for (const auto& e : mEffects) out << "  " << i++ << ". " << e->describe() << "\n";
    return out.str();
}

} // namespace sdfcloth
