#include <sdfcloth/scene/build.h>

#include <sdfcloth/bake/bake.h>
#include <sdfcloth/io/mesh_io.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/damping.h>
#include <sdfcloth/sim/gravity.h>
#include <sdfcloth/sim/keyframes.h>
#include <sdfcloth/sim/pins.h>
#include <sdfcloth/sim/tethers.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/sim/wind.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace sdfcloth {
namespace {

std::string where(const SceneDesc& scene, const std::string& keyPath)
{
    return (scene.sourceName.empty() ? std::string("scene") : scene.sourceName) + ": " + keyPath + ": ";
}

/// Runs f(); an Error it throws is rethrown as the same type with "<scene>: <keyPath>: " first.
template <class F>
auto withKeyPath(const SceneDesc& scene, const std::string& keyPath, F&& f) -> decltype(f())
{
    try {
        return f();
    } catch (const ValueError& e) {
        throw ValueError(where(scene, keyPath) + e.what());
    } catch (const FormatError& e) {
        throw FormatError(where(scene, keyPath) + e.what());
    } catch (const IoError& e) {
        throw IoError(where(scene, keyPath) + e.what());
    }
}

ClothModel buildModel(const SceneDesc& scene)
{
    const ClothDesc& c = scene.cloth;
    const float density = scene.material.densityKgPerM2;
    if (c.rectangle && c.mesh) throw ValueError(where(scene, "cloth") + "both rectangle and mesh given");
    if (c.rectangle) {
        return withKeyPath(scene, "cloth.rectangle", [&] { return makeRectangleModel(*c.rectangle, density); });
    }
    if (!c.mesh) throw ValueError(where(scene, "cloth") + "neither rectangle nor mesh given");
    const MeshClothDesc& m = *c.mesh;
    TriMesh mesh = withKeyPath(scene, "cloth.mesh.path", [&] { return loadMesh(m.path); });
    for (Vec3f& p : mesh.positions) p = p * m.scale + m.translate;
    return withKeyPath(scene, "cloth.mesh.path", [&] { return makeClothModel(std::move(mesh), density); });
}

void checkVertices(const SceneDesc& scene, const std::string& key, const std::vector<std::uint32_t>& vertices,
                   std::size_t vertexCount)
{
    if (vertices.empty()) throw ValueError(where(scene, key + ".vertices") + "no vertices");
    for (std::size_t j = 0; j < vertices.size(); ++j) {
        if (vertices[j] >= vertexCount) {
            throw ValueError(where(scene, key + ".vertices[" + std::to_string(j) + "]") + "vertex " +
                             std::to_string(vertices[j]) + " out of range: the cloth has " +
                             std::to_string(vertexCount) + " vertices");
        }
    }
}

RigidTrack makeTrack(const std::vector<MotionKey>& keys, bool withRotation, const RigidTrackSettings& settings = {})
{
    std::vector<RigidKey> out;
    out.reserve(keys.size());
    for (const MotionKey& k : keys) {
        RigidKey r;
        r.time = k.timeS;
        r.translate = k.translateM;
        if (withRotation) r.rotateDegrees = k.rotateDeg;
        out.push_back(r);
    }
    return RigidTrack(std::move(out), settings);
}

std::string fileName(const std::string& path)
{
    const std::size_t s = path.find_last_of("/\\");
    return s == std::string::npos ? path : path.substr(s + 1);
}

/// The "union" shape: phi = min over members, the gradient of the member that gives it (ties:
/// the first, so results do not depend on evaluation order).
class UnionSdf final : public Sdf {
public:
    explicit UnionSdf(std::vector<SdfPtr> members) : mMembers(std::move(members)) {}
    float wsValueAndGradient(const Vec3f& p, Vec3f* grad) const override
    {
        float best = INFINITY;
        for (const SdfPtr& m : mMembers) {
            Vec3f g;
            const float v = m->wsValueAndGradient(p, &g);
            if (v < best) {
                best = v;
                if (grad) *grad = g;
            }
        }
        return best;
    }
    /// phi = min of the members: no higher than the lowest of their ceilings.
    float valueCeiling() const override
    {
        float c = INFINITY;
        for (const SdfPtr& m : mMembers) c = std::min(c, m->valueCeiling());
        return c;
    }
    /// phi = min of the members: it changes no faster than the fastest of them.
    float gradientBound() const override
    {
        float b = 0.f;
        for (const SdfPtr& m : mMembers) b = std::max(b, m->gradientBound());
        return b;
    }
    BBox3f wsBounds() const override
    {
        BBox3f b;
        for (const SdfPtr& m : mMembers) {
            const BBox3f mb = m->wsBounds();
            b.expand(mb.min);
            b.expand(mb.max);
        }
        return b;
    }
    std::string describe() const override
    {
        std::string s = "union of " + std::to_string(mMembers.size()) + " shapes:";
        for (const SdfPtr& m : mMembers) s += " [" + m->describe() + "]";
        return s;
    }

private:
    std::vector<SdfPtr> mMembers;
};

struct ShapeBuilder {
    const SceneDesc& scene;
    std::string key; // effects.colliders[i].sdf
    std::string* label;
    double minExteriorBandM = 0.0; // the collider's contact shell (VdbSdfSettings)

    SdfPtr operator()(const VdbColliderDesc& d) const
    {
        *label = fileName(d.path);
        openvdb::FloatGrid::Ptr grid = withKeyPath(scene, key + ".vdb", [&] { return readFloatGrid(d.path, d.gridName); });
        return gridSdf(d, grid, d.path);
    }
    /// `grid` (from `source`: a file, or what a host handed over) checked as a collider level
    /// set and read as the desc says.
    SdfPtr gridSdf(const VdbColliderDesc& d, const openvdb::FloatGrid::Ptr& grid, const std::string& source) const
    {
        if (grid->getGridClass() != openvdb::GRID_LEVEL_SET) {
            throw ValueError(where(scene, key + ".vdb") + source + ": grid \"" + grid->getName() +
                             "\" is not a level set (grid class \"" +
                             openvdb::GridBase::gridClassToString(grid->getGridClass()) +
                             "\"); bake one with sdfbake");
        }
        if (const std::string problem = levelSetMeaningProblem(*grid); !problem.empty())
            throw ValueError(where(scene, key + ".vdb") + source + ": grid \"" + grid->getName() + "\" " + problem);
        return withKeyPath(scene, key + ".vdb", [&] {
            VdbSdfSettings vs;
            vs.interpolation = d.interpolation;
            vs.readPath = d.readPath;
            vs.farField = d.farField;
            vs.minExteriorBandM = minExteriorBandM;
            try {
                return SdfPtr(std::make_shared<VdbSdf>(openvdb::FloatGrid::ConstPtr(grid), vs));
            } catch (const ValueError& e) { // the grid's own problems (voxels, values): name where it came from
                throw ValueError(source + ": " + e.what());
            }
        });
    }
    SdfPtr operator()(const PlaneColliderDesc& d) const
    {
        *label = "plane";
        return withKeyPath(scene, key + ".plane",
                           [&] { return SdfPtr(std::make_shared<PlaneSdf>(d.normal, d.offsetM)); });
    }
    SdfPtr operator()(const SphereColliderDesc& d) const
    {
        *label = "sphere";
        return withKeyPath(scene, key + ".sphere",
                           [&] { return SdfPtr(std::make_shared<SphereSdf>(d.centerM, d.radiusM)); });
    }
    SdfPtr operator()(const BoxColliderDesc& d) const
    {
        *label = "box";
        return withKeyPath(scene, key + ".box", [&] {
            return SdfPtr(std::make_shared<BoxSdf>(d.centerM, d.halfExtentsM, d.roundingM));
        });
    }
    SdfPtr operator()(const CapsuleColliderDesc& d) const
    {
        *label = "capsule";
        return withKeyPath(scene, key + ".capsule",
                           [&] { return SdfPtr(std::make_shared<CapsuleSdf>(d.aM, d.bM, d.radiusM)); });
    }
    SdfPtr operator()(const ConeColliderDesc& d) const
    {
        *label = "cone";
        return withKeyPath(scene, key + ".cone", [&] {
            return SdfPtr(std::make_shared<ConeSdf>(d.baseM, d.apexM, d.baseRadiusM));
        });
    }
    SdfPtr operator()(const TorusColliderDesc& d) const
    {
        *label = "torus";
        return withKeyPath(scene, key + ".torus", [&] {
            return SdfPtr(std::make_shared<TorusSdf>(d.centerM, d.majorRadiusM, d.minorRadiusM));
        });
    }
    SdfPtr operator()(const UnionColliderDesc& d) const
    {
        std::vector<SdfPtr> members;
        for (std::size_t i = 0; i < d.members.size(); ++i) {
            std::string l;
            members.push_back(std::visit(
                ShapeBuilder{scene, key + ".union[" + std::to_string(i) + "]", &l, minExteriorBandM}, d.members[i]));
        }
        *label = "union";
        return std::make_shared<UnionSdf>(std::move(members));
    }
};

/// The collider's Sdf: its shape, or with "sample" that shape sampled into a level set over its
/// bounds (or the given region) grown by the band, read as a VdbSdf.
SdfPtr colliderSdf(const SceneDesc& scene, const ColliderDesc& c, const std::string& key, std::string* label)
{
    // Grids hold distances at least out to the contact shell (VdbSdfSettings::minExteriorBandM).
    const double shell = double(c.settings.detect.thickness) + double(c.settings.detect.margin);
    SdfPtr exact = std::visit(ShapeBuilder{scene, key, label, shell}, c.shape);
    if (!c.sample) return exact;
    const ColliderSampleDesc& sd = *c.sample;
    BBox3f r = sd.region ? *sd.region : exact->wsBounds();
    bool finite = !r.empty();
    for (int a = 0; a < 3; ++a) finite = finite && std::isfinite(r.min[a]) && std::isfinite(r.max[a]);
    if (!finite) {
        throw ValueError(where(scene, key + ".sample") + "the shape (" + exact->describe() +
                         ") is unbounded: give sample.region {\"min\", \"max\"} to sample");
    }
    const double h = sd.voxelSizeM;
    // Unless the scene says, sampled out to the contact shell at least, as a baked grid is
    // widened to it (exact values here, not a sweep).
    // (At most 35 voxels, as a grid is widened by at most 32.)
    const double ext =
        h * (sd.exteriorVoxels ? double(*sd.exteriorVoxels) : std::clamp(std::ceil((shell + 0.5 * h) / h), 3.0, 35.0));
    const double in = h * sd.interiorVoxels;
    const float pad = float(std::max(ext, in) + h);
    r.min = r.min - Vec3f{pad, pad, pad};
    r.max = r.max + Vec3f{pad, pad, pad};
    openvdb::FloatGrid::Ptr grid =
        withKeyPath(scene, key + ".sample", [&] { return sampleSdfLevelSet(*exact, r, h, ext, in); });
    *label = "sampled " + *label;
    return withKeyPath(scene, key + ".sample", [&] {
        VdbSdfSettings vs;
        vs.interpolation = sd.interpolation;
        vs.readPath = sd.readPath;
        return SdfPtr(std::make_shared<VdbSdf>(openvdb::FloatGrid::ConstPtr(grid), vs));
    });
}


/// Positions are 32-bit floats: 2^-23 of their magnitude apart (7.8 mm at 1e5 m from the origin).
/// Where that spacing reaches a sixteenth of the cloth's shortest edge or of a collider's
/// contact thickness, edges and contacts are lost in round-off (the cloth shakes or explodes),
/// so the scene is refused, saying how far out it is and how to fix it.
void checkFloatSpacing(const SceneDesc& scene, const ClothModel& model)
{
    float farthest = 0.f;
    for (const Vec3f& p : model.rest.positions)
        farthest = std::max({farthest, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    if (!(farthest > 0.f) || !std::isfinite(farthest)) return;
    const double spacing = double(std::nextafter(farthest, INFINITY) - farthest);
    double shortest = INFINITY;
    std::string what;
    for (const Edge& e : model.edges) {
        const double l = length(model.rest.positions[e[0]] - model.rest.positions[e[1]]);
        if (l > 0.0 && l < shortest) shortest = l, what = "its shortest edge";
    }
    for (const ColliderDesc& c : scene.effects.colliders) {
        const double t = c.settings.detect.thickness;
        if (t > 0.0 && t < shortest) shortest = t, what = "a collider's contact thickness";
    }
    if (!(spacing * 16.0 > shortest)) return;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the cloth reaches %.3g m from the origin, where 32-bit float positions are %.3g mm apart: more "
                  "than 1/16 of %s (%.3g mm); move the scene nearer the origin",
                  double(farthest), spacing * 1e3, what.c_str(), shortest * 1e3);
    throw ValueError(where(scene, "cloth") + buf);
}

} // namespace

SdfPtr buildColliderGridSdf(const SceneDesc& scene, std::size_t index, const openvdb::FloatGrid::Ptr& grid,
                            const std::string& source)
{
    if (index >= scene.effects.colliders.size())
        throw ValueError(where(scene, "effects.colliders") + "no collider " + std::to_string(index));
    const ColliderDesc& c = scene.effects.colliders[index];
    const std::string key = "effects.colliders[" + std::to_string(index) + "].sdf";
    const auto* vdb = std::get_if<VdbColliderDesc>(&c.shape);
    if (!vdb) throw ValueError(where(scene, key) + "not a vdb collider: only a grid collider takes another grid");
    if (!grid) throw ValueError(where(scene, key) + source + ": no grid");
    std::string label;
    const double shell = double(c.settings.detect.thickness) + double(c.settings.detect.margin);
    return ShapeBuilder{scene, key, &label, shell}.gridSdf(*vdb, grid, source);
}

SdfPtr buildColliderSdf(const SceneDesc& scene, std::size_t index)
{
    if (index >= scene.effects.colliders.size())
        throw ValueError(where(scene, "effects.colliders") + "no collider " + std::to_string(index));
    std::string label;
    return colliderSdf(scene, scene.effects.colliders[index], "effects.colliders[" + std::to_string(index) + "].sdf",
                       &label);
}

Simulation buildSimulation(const SceneDesc& scene)
{
    if (!(scene.frameRateHz > 0.0)) throw ValueError(where(scene, "frame_rate") + "must be > 0");
    if (scene.substeps < 1) throw ValueError(where(scene, "substeps") + "must be >= 1");

    ClothModel model = buildModel(scene);
    const EffectsDesc& fx = scene.effects;
    const std::size_t nv = model.vertexCount();
    checkFloatSpacing(scene, model);

    // Vertex selections are checked against the cloth actually built (a mesh cloth's vertex
    // count is only known now) before anything else is constructed.
    for (std::size_t i = 0; i < fx.pins.size(); ++i)
        checkVertices(scene, "effects.pins[" + std::to_string(i) + "]", fx.pins[i].vertices, nv);
    for (std::size_t i = 0; i < fx.kinematicPins.size(); ++i)
        checkVertices(scene, "effects.kinematic_pins[" + std::to_string(i) + "]", fx.kinematicPins[i].vertices, nv);
    // Point masses before pins: a pinned vertex keeps inverse mass 0 whatever it weighs.
    for (std::size_t i = 0; i < scene.material.pointMasses.size(); ++i) {
        const PointMassDesc& pm = scene.material.pointMasses[i];
        const std::string key = "material.point_masses[" + std::to_string(i) + "]";
        checkVertices(scene, key, pm.vertices, nv);
        withKeyPath(scene, key, [&] { addPointMass(model, pm.vertices, pm.massKg); });
    }

    std::vector<std::unique_ptr<Effect>> effects;
    std::vector<ColliderEffect*> colliders;
    if (fx.gravity) {
        effects.push_back(withKeyPath(scene, "effects.gravity",
                                      [&] { return makeGravityEffect(fx.gravity->accelerationMPerS2); }));
    }
    if (fx.wind) {
        const WindDesc& w = *fx.wind;
        effects.push_back(withKeyPath(scene, "effects.wind", [&] {
            return makeWindEffect(model, w.velocityMPerS, w.drag, w.lift, w.airDensityKgPerM3);
        }));
    }
    if (fx.stretch) {
        effects.push_back(withKeyPath(scene, "effects.stretch", [&] {
            return std::unique_ptr<Effect>(makeStretchEffect(model, fx.stretch->compliance, fx.stretch->iterations,
                                                                    fx.stretch->solver));
        }));
    }
    if (fx.shear) {
        effects.push_back(withKeyPath(scene, "effects.shear", [&] {
            return std::unique_ptr<Effect>(makeShearEffect(model, fx.shear->compliance, fx.shear->iterations, fx.shear->solver));
        }));
    }
    if (fx.bending) {
        effects.push_back(withKeyPath(scene, "effects.bending", [&] {
            return std::unique_ptr<Effect>(makeBendingEffect(model, fx.bending->compliance, fx.bending->model));
        }));
    }
    // Pins set invMass = 0 in the model, so they come before the Solver takes it. With stretch
    // the cloth is tethered to them, after every pin (sim/tethers.h): the anchors are all the
    // pinned vertices, however the pins list them.
    for (std::size_t i = 0; i < fx.pins.size(); ++i) {
        effects.push_back(withKeyPath(scene, "effects.pins[" + std::to_string(i) + "]",
                                      [&] { return makePinEffect(model, fx.pins[i].vertices); }));
    }
    for (std::size_t i = 0; i < fx.kinematicPins.size(); ++i) {
        const KinematicPinDesc& k = fx.kinematicPins[i];
        const std::string key = "effects.kinematic_pins[" + std::to_string(i) + "]";
        RigidTrack track = withKeyPath(scene, key + ".keys", [&] { return makeTrack(k.keys, false); });
        effects.push_back(withKeyPath(scene, key, [&] { return makePinEffect(model, k.vertices, track); }));
    }
    if (buildsTethers(fx))
        effects.push_back(withKeyPath(scene, "effects.tethers", [&] { return makeTetherEffect(model, *fx.tethers); }));
    for (std::size_t i = 0; i < fx.colliders.size(); ++i) {
        const ColliderDesc& c = fx.colliders[i];
        const std::string key = "effects.colliders[" + std::to_string(i) + "]";
        std::string label;
        SdfPtr sdf = colliderSdf(scene, c, key + ".sdf", &label);
        ColliderSettings cs = c.settings;
        cs.label = label;
        if (!c.motion.empty())
            cs.motion = withKeyPath(scene, key + ".motion.keys", [&] { return makeTrack(c.motion, true, c.motionSettings); });
        std::unique_ptr<ColliderEffect> collider =
            withKeyPath(scene, key, [&] { return makeColliderEffect(model, sdf, cs); });
        colliders.push_back(collider.get());
        effects.push_back(std::move(collider));
    }
    // After the colliders: the last say on an edge's length in a substep (sim/stretch.h).
    if (fx.stretch && fx.stretch->strainLimit) {
        effects.push_back(withKeyPath(scene, "effects.stretch.strain_limit", [&] {
            return std::unique_ptr<Effect>(std::make_unique<StrainLimitEffect>(model, *fx.stretch->strainLimit,
                                                                                     fx.stretch->solver));
        }));
    }
    if (fx.damping) {
        effects.push_back(withKeyPath(scene, "effects.damping",
                                      [&] { return makeDampingEffect(fx.damping->coefficientPerS); }));
    }

    Simulation sim;
    sim.solver = std::make_unique<Solver>(std::move(model), std::move(effects), SolverSettings{scene.substeps});
    sim.state = makeRestState(sim.solver->model());
    sim.frameDt = float(scene.frameDtS());
    sim.colliders = std::move(colliders);
    return sim;
}

std::unique_ptr<JitterMeter> makeJitterMeter(const SceneDesc& scene, const Simulation& sim)
{
    if (!scene.metrics.jitter) return nullptr;
    const JitterMetricDesc& j = *scene.metrics.jitter;
    const std::string where = scene.sourceName + ": metrics.jitter.";
    if (j.collider >= sim.colliders.size() || !sim.colliders[j.collider]) {
        throw ValueError(where + "collider: collider " + std::to_string(j.collider) + " does not exist (the scene has " +
                         std::to_string(sim.colliders.size()) + ")");
    }
    const std::size_t n = sim.state.x.size();
    if (j.vertex >= n) {
        throw ValueError(where + "vertex: vertex " + std::to_string(j.vertex) + " out of range: the cloth has " +
                         std::to_string(n) + " vertices");
    }
    JitterSettings js;
    js.startTimeS = j.startS;
    js.contactDistanceM = j.contactDistanceM;
    js.traceVertex = j.vertex;
    return std::make_unique<JitterMeter>(n, *sim.colliders[j.collider], js);
}

} // namespace sdfcloth
