// Scene file parsing and strict validation (see docs/scene-format.md).
#include <sdfcloth/scene/scene.h>

#include <sdfcloth/scene/json_reader.h>

#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>
#include <variant>

namespace fs = std::filesystem;

namespace sdfcloth {

std::size_t ClothDesc::knownVertexCount() const
{
    return rectangle ? std::size_t(rectangle->rows) * std::size_t(rectangle->columns) : 0;
}

const char* toString(BendingModel m) { return m == BendingModel::Dihedral ? "dihedral" : "isometric"; }

const char* toString(QualityPreset q)
{
    switch (q) {
    case QualityPreset::Draft: return "draft";
    case QualityPreset::Production: return "production";
    case QualityPreset::Hero: return "hero";
    }
    return "?";
}

QualityPreset qualityPresetFromString(const std::string& s)
{
    for (QualityPreset q : {QualityPreset::Draft, QualityPreset::Production, QualityPreset::Hero})
        if (s == toString(q)) return q;
    throw ValueError("unknown quality preset '" + s + "' (draft, production, hero)");
}

// The values come from the measured front (sdfcloth bench accuracy; docs/benchmarks.md, "What accuracy costs").
// Solids with sharp features keep vertex+edge+face contacts: the only set that holds a tip under
// a face (hard-cone) as well as an edge across one (hard-box-edge). The cone tip also needs the
// search: with warm starts 1 iteration holds it at 5 substeps (cold searches needed 10), at 2
// substeps no count does. The presets keep 10: an element culled until now (a cloth arriving
// fast) and a swept contact search cold.
// Smooth solids get vertex contacts (qualityContacts). Substeps buy the rest of the accuracy.
QualitySettings qualitySettings(QualityPreset q)
{
    QualitySettings s;
    switch (q) {
    case QualityPreset::Draft:
        s.substeps = 5;
        s.iterations = 10;
        break;
    case QualityPreset::Production:
        s.substeps = 10;
        s.iterations = 10;
        break;
    case QualityPreset::Hero:
        s.substeps = 20;
        s.iterations = 20;
        break;
    }
    return s;
}

namespace {
/// The smallest convex radius of curvature of a collider's solid, m: infinite for a plane, 0
/// where it has sharp convex features (a box's edges and corners without rounding, a cone's tip)
/// or where the shape is not known (a .vdb grid). A union's is its members' smallest (where
/// members meet the surface is concave, which cannot reach between vertices).
struct ConvexRadius {
    float operator()(const VdbColliderDesc&) const { return 0.f; }
    float operator()(const PlaneColliderDesc&) const { return INFINITY; }
    float operator()(const SphereColliderDesc& d) const { return d.radiusM; }
    float operator()(const BoxColliderDesc& d) const { return d.roundingM; }
    float operator()(const CapsuleColliderDesc& d) const { return d.radiusM; }
    float operator()(const TorusColliderDesc& d) const { return d.minorRadiusM; }
    float operator()(const ConeColliderDesc&) const { return 0.f; }
    float operator()(const UnionColliderDesc& d) const
    {
        float r = INFINITY;
        for (const AnalyticShapeDesc& m : d.members) r = std::min(r, std::visit(*this, m));
        return r;
    }
};
} // namespace

float qualityElementSagitta(const SceneDesc& scene, const ColliderDesc& c)
{
    const float radius = std::visit(ConvexRadius{}, c.shape);
    if (!scene.cloth.rectangle) return INFINITY;
    const RectangleSettings& r = *scene.cloth.rectangle;
    const float du = r.width / float(std::max(1, r.columns - 1)), dv = r.height / float(std::max(1, r.rows - 1));
    // A right triangle's circumcircle has the hypotenuse (the cell diagonal) as its diameter.
    const float circum2 = 0.25f * (du * du + dv * dv);
    if (!(radius > 0.f)) return INFINITY;
    return std::isinf(radius) ? 0.f : circum2 / (2.f * radius);
}

ContactSet qualityContacts(const SceneDesc& scene, const ColliderDesc& c, const QualitySettings& qs)
{
    return qualityElementSagitta(scene, c) <= 0.25f * c.settings.detect.thickness ? ContactSet::Vertex : qs.contacts;
}

void overlay(ColliderSettings& s, const ColliderQualityKnobs& k)
{
    if (k.contacts) s.detect.set = *k.contacts;
    if (k.response) s.response = *k.response;
    if (k.optimizer) s.detect.search.optimizer = *k.optimizer;
    if (k.iterations) s.detect.search.iterations = *k.iterations;
    if (k.culling) s.detect.culling = *k.culling;
}

void applyQualityPreset(SceneDesc& scene, QualityPreset q, bool overrideFile)
{
    const QualitySettings qs = qualitySettings(q);
    scene.quality = q;
    scene.substeps = scene.fileSubsteps && !overrideFile ? *scene.fileSubsteps : qs.substeps;
    for (ColliderDesc& c : scene.effects.colliders) {
        overlay(c.settings, {qualityContacts(scene, c, qs), qs.response, qs.optimizer, qs.iterations, qs.culling});
        if (!overrideFile) overlay(c.settings, c.fileKnobs);
    }
}

namespace {

// Upper bounds that catch typos and hostile input, not physics.
constexpr int kMaxGridSide = 4096;
constexpr std::size_t kMaxGridVertices = 4u << 20; // 4M vertices
constexpr int kMaxFrames = 10'000'000;
constexpr int kMaxSubsteps = 10'000;
constexpr double kMaxFrameRate = 1e6;
constexpr std::size_t kMaxKeys = 1'000'000;
constexpr int kMaxSearchIterations = 10'000;
constexpr long long kMaxContactsLimit = 1'000'000'000;




/// Everything one parse needs: the name errors start with and the folder paths resolve against.
class Parser : public JsonReader {
public:
    using JsonReader::JsonReader;

    // ---- scene pieces -----------------------------------------------------------------------
    ClothDesc cloth(const Json& v, const std::string& path) const
    {
        checkKeys(v, path, {"rectangle", "mesh"});
        const Json* r = find(v, "rectangle");
        const Json* m = find(v, "mesh");
        if (r && m) valueError(path, "give exactly one of \"rectangle\" and \"mesh\", not both");
        if (!r && !m) formatError(path, "missing \"rectangle\" or \"mesh\" (give exactly one)");
        ClothDesc c;
        if (r) c.rectangle = rectangle(*r, jsonChild(path, "rectangle"));
        if (m) c.mesh = mesh(*m, jsonChild(path, "mesh"));
        return c;
    }

    RectangleSettings rectangle(const Json& v, const std::string& path) const
    {
        checkKeys(v, path, {"width", "height", "columns", "rows", "center", "u_axis", "v_axis"});
        RectangleSettings r;
        opt(v, path, "width", [&](const Json& x, const std::string& p) { r.width = positive(x, p); });
        opt(v, path, "height", [&](const Json& x, const std::string& p) { r.height = positive(x, p); });
        opt(v, path, "columns", [&](const Json& x, const std::string& p) { r.columns = int(integer(x, p, 2, kMaxGridSide)); });
        opt(v, path, "rows", [&](const Json& x, const std::string& p) { r.rows = int(integer(x, p, 2, kMaxGridSide)); });
        if (std::size_t(r.rows) * std::size_t(r.columns) > kMaxGridVertices)
            valueError(path, "rows x columns = " + std::to_string(std::size_t(r.rows) * r.columns) +
                                 " vertices, more than the limit of " + std::to_string(kMaxGridVertices));
        opt(v, path, "center", [&](const Json& x, const std::string& p) { r.center = vec3(x, p); });
        opt(v, path, "u_axis", [&](const Json& x, const std::string& p) { r.uAxis = nonZeroVec3(x, p); });
        opt(v, path, "v_axis", [&](const Json& x, const std::string& p) { r.vAxis = nonZeroVec3(x, p); });
        const Vec3f u = normalizedOrZero(r.uAxis), w = normalizedOrZero(r.vAxis);
        if (length(cross(u, w)) < 1e-4f) valueError(jsonChild(path, "v_axis"), "must not be parallel to u_axis");
        return r;
    }

    MeshClothDesc mesh(const Json& v, const std::string& path) const
    {
        checkKeys(v, path, {"path", "transform"});
        MeshClothDesc m;
        m.path = filePath(require(v, path, "path"), jsonChild(path, "path"));
        opt(v, path, "transform", [&](const Json& t, const std::string& p) {
            checkKeys(t, p, {"translate", "scale"});
            opt(t, p, "translate", [&](const Json& x, const std::string& q) { m.translate = vec3(x, q); });
            opt(t, p, "scale", [&](const Json& x, const std::string& q) { m.scale = positive(x, q); });
        });
        return m;
    }

    BendingModel bendingModel(const Json& v, const std::string& path) const
    {
        return enumValue<BendingModel>(v, path, {{"dihedral", BendingModel::Dihedral}, {"isometric", BendingModel::Isometric}});
    }

    DistanceSolver distanceSolver(const Json& v, const std::string& path) const
    {
        return enumValue<DistanceSolver>(v, path, {{"chains", DistanceSolver::Chains}, {"gauss-seidel", DistanceSolver::GaussSeidel}});
    }

    /// The bending model a cloth gets unless its material names one (MaterialDesc::bending).
    static BendingModel defaultBending(const ClothDesc& cloth)
    {
        return cloth.rectangle ? BendingModel::Isometric : BendingModel::Dihedral;
    }

    MaterialDesc material(const Json& v, const std::string& path, const ClothDesc& cloth) const
    {
        checkKeys(v, path, {"density", "stretch_compliance", "shear_compliance", "bend_compliance", "bending",
                            "damping", "thickness", "friction", "point_masses"});
        MaterialDesc m;
        m.bending = defaultBending(cloth);
        opt(v, path, "density", [&](const Json& x, const std::string& p) { m.densityKgPerM2 = positive(x, p); });
        opt(v, path, "stretch_compliance", [&](const Json& x, const std::string& p) { m.stretchCompliance = nonNegative(x, p); });
        opt(v, path, "shear_compliance", [&](const Json& x, const std::string& p) { m.shearCompliance = nonNegative(x, p); });
        opt(v, path, "bend_compliance", [&](const Json& x, const std::string& p) { m.bendCompliance = nonNegative(x, p); });
        opt(v, path, "bending", [&](const Json& x, const std::string& p) { m.bending = bendingModel(x, p); });
        opt(v, path, "damping", [&](const Json& x, const std::string& p) { m.dampingPerS = nonNegative(x, p); });
        opt(v, path, "thickness", [&](const Json& x, const std::string& p) { m.thicknessM = positive(x, p); });
        opt(v, path, "friction", [&](const Json& x, const std::string& p) { m.friction = nonNegative(x, p); });
        opt(v, path, "point_masses", [&](const Json& x, const std::string& p) {
            requireArray(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
                const std::string q = jsonChild(p, i);
                requireObject(x[i], q);
                checkKeys(x[i], q, {"vertices", "grid_row", "grid_column", "mass"});
                PointMassDesc pm{selection(x[i], q, cloth), 0.f};
                pm.massKg = positive(require(x[i], q, "mass"), jsonChild(q, "mass"));
                m.pointMasses.push_back(std::move(pm));
            }
        });
        return m;
    }

    /// Key list: non-empty array of {time, translate[, rotate_deg]}, times strictly increasing.
    std::vector<MotionKey> keys(const Json& v, const std::string& path, bool allowRotation) const
    {
        requireArray(v, path);
        if (v.empty()) valueError(path, "must have at least one key");
        if (v.size() > kMaxKeys) valueError(path, "more than " + std::to_string(kMaxKeys) + " keys");
        std::vector<MotionKey> out;
        out.reserve(v.size());
        for (std::size_t i = 0; i < v.size(); ++i) {
            const std::string p = jsonChild(path, i);
            if (allowRotation) checkKeys(v[i], p, {"time", "translate", "rotate_deg"});
            else checkKeys(v[i], p, {"time", "translate"});
            MotionKey k;
            k.timeS = number(require(v[i], p, "time"), jsonChild(p, "time"));
            if (k.timeS < 0.0) valueError(jsonChild(p, "time"), "must be >= 0, got " + formatNumber(k.timeS));
            if (i > 0 && !(k.timeS > out.back().timeS))
                valueError(jsonChild(p, "time"), "key times must strictly increase (" + formatNumber(k.timeS) +
                                                 " after " + formatNumber(out.back().timeS) + ")");
            opt(v[i], p, "translate", [&](const Json& x, const std::string& q) { k.translateM = vec3(x, q); });
            if (allowRotation)
                opt(v[i], p, "rotate_deg", [&](const Json& x, const std::string& q) { k.rotateDeg = vec3(x, q); });
            out.push_back(k);
        }
        return out;
    }

    /// Resolves a vertex selection (exactly one of vertices, grid_row, grid_column) inside the
    /// object `v`, whose other keys the caller checks.
    std::vector<std::uint32_t> selection(const Json& v, const std::string& path, const ClothDesc& cloth) const
    {
        const Json* verts = find(v, "vertices");
        const Json* row = find(v, "grid_row");
        const Json* col = find(v, "grid_column");
        const int given = (verts != nullptr) + (row != nullptr) + (col != nullptr);
        if (given == 0) formatError(path, "missing the vertices to hold: give one of \"vertices\", \"grid_row\", \"grid_column\"");
        if (given > 1) valueError(path, "give only one of \"vertices\", \"grid_row\", \"grid_column\"");
        const std::size_t n = cloth.knownVertexCount();
        std::vector<std::uint32_t> out;
        if (verts) {
            const std::string p = jsonChild(path, "vertices");
            requireArray(*verts, p);
            if (verts->empty()) valueError(p, "must list at least one vertex");
            std::set<std::uint32_t> seen;
            const long long hi = n ? (long long)n - 1 : (long long)UINT32_MAX;
            for (std::size_t i = 0; i < verts->size(); ++i) {
                const std::string q = jsonChild(p, i);
                if (n && (*verts)[i].is_number_integer() && (*verts)[i].get<long long>() > hi)
                    valueError(q, "vertex " + std::to_string((*verts)[i].get<long long>()) +
                                      " out of range: the cloth has " + std::to_string(n) + " vertices");
                const auto idx = std::uint32_t(integer((*verts)[i], q, 0, hi));
                if (!seen.insert(idx).second) valueError(q, "vertex " + std::to_string(idx) + " listed twice");
                out.push_back(idx);
            }
            return out;
        }
        if (!cloth.rectangle)
            valueError(jsonChild(path, row ? "grid_row" : "grid_column"), "needs a rectangle cloth (use \"vertices\" for a mesh)");
        const int rows = cloth.rectangle->rows, cols = cloth.rectangle->columns;
        if (row) {
            const int r = int(integer(*row, jsonChild(path, "grid_row"), 0, rows - 1));
            for (int c = 0; c < cols; ++c) out.push_back(std::uint32_t(r * cols + c));
        } else {
            const int c = int(integer(*col, jsonChild(path, "grid_column"), 0, cols - 1));
            for (int r = 0; r < rows; ++r) out.push_back(std::uint32_t(r * cols + c));
        }
        return out;
    }

    /// "sdf": one shape key, plus "sample" (read by colliderSample) beside an analytic one.
    ColliderShape colliderShape(const Json& v, const std::string& path) const
    {
        requireObject(v, path);
        checkKeys(v, path, {"vdb", "plane", "sphere", "box", "capsule", "torus", "cone", "union", "sample"});
        const std::size_t shapes = v.size() - (v.contains("sample") ? 1 : 0);
        if (shapes == 0) formatError(path, "must name one shape: vdb, plane, sphere, box, capsule, torus, cone or union");
        if (shapes > 1) valueError(path, "must name exactly one shape, got " + std::to_string(shapes));
        auto it = v.begin();
        if (it.key() == "sample") ++it;
        const std::string kind = it.key();
        const Json& s = it.value();
        const std::string p = jsonChild(path, kind);
        if (kind == "vdb") {
            if (v.contains("sample")) valueError(jsonChild(path, "sample"), "applies to analytic shapes only (a vdb is already a grid)");
            VdbColliderDesc d;
            d.path = filePath(s, p);
            return d;
        }
        if (kind == "union") {
            requireArray(s, p);
            if (s.size() < 2 || s.size() > kMaxUnionMembers)
                valueError(p, "must list 2 to " + std::to_string(kMaxUnionMembers) + " shapes, got " + std::to_string(s.size()));
            UnionColliderDesc u;
            for (std::size_t i = 0; i < s.size(); ++i) {
                const std::string q = jsonChild(p, i);
                requireObject(s[i], q);
                checkKeys(s[i], q, {"plane", "sphere", "box", "capsule", "torus", "cone"});
                if (s[i].size() != 1) valueError(q, "must name exactly one analytic shape, got " + std::to_string(s[i].size()));
                const auto m = s[i].begin();
                u.members.push_back(analyticShape(m.key(), m.value(), jsonChild(q, m.key())));
            }
            return u;
        }
        return std::visit([](const auto& d) { return ColliderShape(d); }, analyticShape(kind, s, p));
    }

    /// "sdf.sample" (ColliderSampleDesc), already known to sit beside an analytic shape.
    ColliderSampleDesc colliderSample(const Json& v, const std::string& path) const
    {
        checkKeys(v, path, {"voxel_size", "exterior_voxels", "interior_voxels", "region"});
        ColliderSampleDesc d;
        d.voxelSizeM = positive(require(v, path, "voxel_size"), jsonChild(path, "voxel_size"));
        opt(v, path, "exterior_voxels", [&](const Json& x, const std::string& q) { d.exteriorVoxels = positive(x, q); });
        opt(v, path, "interior_voxels", [&](const Json& x, const std::string& q) { d.interiorVoxels = positive(x, q); });
        opt(v, path, "region", [&](const Json& x, const std::string& q) {
            checkKeys(x, q, {"min", "max"});
            BBox3f b;
            b.min = vec3(require(x, q, "min"), jsonChild(q, "min"));
            b.max = vec3(require(x, q, "max"), jsonChild(q, "max"));
            for (int a = 0; a < 3; ++a)
                if (!(b.min[a] < b.max[a])) valueError(jsonChild(jsonChild(q, "max"), std::size_t(a)), "must be > min, got " + formatNumber(b.max[a]));
            d.region = b;
        });
        return d;
    }

    AnalyticShapeDesc analyticShape(const std::string& kind, const Json& s, const std::string& p) const
    {
        if (kind == "plane") {
            checkKeys(s, p, {"normal", "offset"});
            PlaneColliderDesc d;
            opt(s, p, "normal", [&](const Json& x, const std::string& q) { d.normal = nonZeroVec3(x, q); });
            opt(s, p, "offset", [&](const Json& x, const std::string& q) { d.offsetM = floatValue(x, q); });
            return d;
        }
        if (kind == "sphere") {
            checkKeys(s, p, {"center", "radius"});
            SphereColliderDesc d;
            opt(s, p, "center", [&](const Json& x, const std::string& q) { d.centerM = vec3(x, q); });
            d.radiusM = positive(require(s, p, "radius"), jsonChild(p, "radius"));
            return d;
        }
        if (kind == "box") {
            checkKeys(s, p, {"center", "half_extents", "rounding"});
            BoxColliderDesc d;
            opt(s, p, "center", [&](const Json& x, const std::string& q) { d.centerM = vec3(x, q); });
            const std::string hp = jsonChild(p, "half_extents");
            d.halfExtentsM = vec3(require(s, p, "half_extents"), hp);
            for (int i = 0; i < 3; ++i)
                if (!(d.halfExtentsM[i] > 0.f)) valueError(jsonChild(hp, std::size_t(i)), "must be > 0, got " + formatNumber(d.halfExtentsM[i]));
            opt(s, p, "rounding", [&](const Json& x, const std::string& q) {
                d.roundingM = nonNegative(x, q);
                const float m = std::min({d.halfExtentsM.x, d.halfExtentsM.y, d.halfExtentsM.z});
                if (d.roundingM > m) valueError(q, "must be <= the smallest half extent (" + formatNumber(m) + "), got " + formatNumber(d.roundingM));
            });
            return d;
        }
        if (kind == "capsule") {
            checkKeys(s, p, {"a", "b", "radius"});
            CapsuleColliderDesc d;
            d.aM = vec3(require(s, p, "a"), jsonChild(p, "a"));
            d.bM = vec3(require(s, p, "b"), jsonChild(p, "b"));
            d.radiusM = positive(require(s, p, "radius"), jsonChild(p, "radius"));
            return d;
        }
        if (kind == "cone") {
            checkKeys(s, p, {"base", "apex", "base_radius"});
            ConeColliderDesc d;
            d.baseM = vec3(require(s, p, "base"), jsonChild(p, "base"));
            d.apexM = vec3(require(s, p, "apex"), jsonChild(p, "apex"));
            d.baseRadiusM = positive(require(s, p, "base_radius"), jsonChild(p, "base_radius"));
            const float h = length(d.apexM - d.baseM);
            if (!(h > 0.f) || !std::isfinite(h))
                valueError(jsonChild(p, "apex"), "must differ from base (the cone needs a non-zero, finite height)");
            return d;
        }
        // torus (checkKeys allowed nothing else)
        if (kind != "torus") valueError(p, "unknown shape"); // union members: nothing else reaches here
        checkKeys(s, p, {"center", "major_radius", "minor_radius"});
        TorusColliderDesc d;
        opt(s, p, "center", [&](const Json& x, const std::string& q) { d.centerM = vec3(x, q); });
        d.majorRadiusM = positive(require(s, p, "major_radius"), jsonChild(p, "major_radius"));
        d.minorRadiusM = positive(require(s, p, "minor_radius"), jsonChild(p, "minor_radius"));
        return d;
    }

    /// The collider's "search" keys, into its detection settings (ranges: ContactDetectSettings::check()).
    void colliderSearch(const Json& v, const std::string& path, ContactDetectSettings& d) const
    {
        checkKeys(v, path, {"optimizer", "iterations", "step_size", "tolerance", "culling", "warm_start", "reuse"});
        opt(v, path, "optimizer", [&](const Json& x, const std::string& p) {
            d.search.optimizer = enumValue<ContactOptimizer>(x, p, {{"pgd", ContactOptimizer::ProjectedGradient},
                                                                    {"frank-wolfe", ContactOptimizer::FrankWolfe}});
        });
        opt(v, path, "iterations", [&](const Json& x, const std::string& p) {
            d.search.iterations = int(integer(x, p, 0, kMaxSearchIterations));
        });
        opt(v, path, "step_size", [&](const Json& x, const std::string& p) { d.search.stepSize = floatValue(x, p); });
        opt(v, path, "tolerance", [&](const Json& x, const std::string& p) { d.search.tolerance = floatValue(x, p); });
        opt(v, path, "culling", [&](const Json& x, const std::string& p) { d.culling = boolean(x, p); });
        opt(v, path, "warm_start", [&](const Json& x, const std::string& p) { d.warmStart = boolean(x, p); });
        opt(v, path, "reuse", [&](const Json& x, const std::string& p) { d.reuseSearches = boolean(x, p); });
    }

    EffectsDesc effects(const Json& v, const std::string& path, const ClothDesc& cloth, const MaterialDesc& mat) const
    {
        checkKeys(v, path, {"gravity", "damping", "wind", "stretch", "shear", "bending", "pins", "kinematic_pins", "tethers",
                            "colliders"});
        EffectsDesc e;
        opt(v, path, "gravity", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"acceleration"});
            GravityDesc g;
            opt(x, p, "acceleration", [&](const Json& y, const std::string& q) { g.accelerationMPerS2 = vec3(y, q); });
            e.gravity = g;
        });
        opt(v, path, "damping", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"coefficient"});
            DampingDesc d{mat.dampingPerS};
            opt(x, p, "coefficient", [&](const Json& y, const std::string& q) { d.coefficientPerS = nonNegative(y, q); });
            e.damping = d;
        });
        opt(v, path, "wind", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"velocity", "drag", "lift", "air_density"});
            WindDesc w;
            w.velocityMPerS = vec3(require(x, p, "velocity"), jsonChild(p, "velocity"));
            opt(x, p, "drag", [&](const Json& y, const std::string& q) { w.drag = nonNegative(y, q); });
            opt(x, p, "lift", [&](const Json& y, const std::string& q) { w.lift = nonNegative(y, q); });
            opt(x, p, "air_density", [&](const Json& y, const std::string& q) { w.airDensityKgPerM3 = positive(y, q); });
            e.wind = w;
        });
        opt(v, path, "stretch", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"compliance", "iterations", "solver", "strain_limit"});
            StretchDesc s{mat.stretchCompliance};
            opt(x, p, "compliance", [&](const Json& y, const std::string& q) { s.compliance = nonNegative(y, q); });
            opt(x, p, "iterations", [&](const Json& y, const std::string& q) { s.iterations = int(integer(y, q, 1, kMaxStretchIterations)); });
            opt(x, p, "solver", [&](const Json& y, const std::string& q) { s.solver = distanceSolver(y, q); });
            opt(x, p, "strain_limit", [&](const Json& y, const std::string& q) {
                if (y.is_boolean() && !y.get<bool>()) {
                    s.strainLimit.reset();
                    return;
                }
                if (!y.is_number()) formatError(q, std::string("must be a number (the largest strain, e.g. 0.08) or false, got ") + jsonTypeName(y));
                const float limit = positive(y, q);
                if (limit > kMaxStrainLimit) valueError(q, "must be <= " + formatNumber(kMaxStrainLimit) + " (a fraction: 0.08 is 8 %), got " + formatNumber(y.get<double>()));
                s.strainLimit = limit;
            });
            e.stretch = s;
        });
        opt(v, path, "shear", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"compliance", "iterations", "solver"});
            if (!cloth.rectangle) valueError(p, "needs a rectangle cloth (shear acts on the grid's quad diagonals)");
            ShearDesc s{mat.shearCompliance};
            opt(x, p, "compliance", [&](const Json& y, const std::string& q) { s.compliance = nonNegative(y, q); });
            opt(x, p, "iterations", [&](const Json& y, const std::string& q) { s.iterations = int(integer(y, q, 1, kMaxStretchIterations)); });
            opt(x, p, "solver", [&](const Json& y, const std::string& q) { s.solver = distanceSolver(y, q); });
            e.shear = s;
        });
        opt(v, path, "bending", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"compliance", "model"});
            BendingDesc b{mat.bendCompliance, mat.bending};
            opt(x, p, "compliance", [&](const Json& y, const std::string& q) { b.compliance = nonNegative(y, q); });
            opt(x, p, "model", [&](const Json& y, const std::string& q) { b.model = bendingModel(y, q); });
            e.bending = b;
        });

        opt(v, path, "tethers", [&](const Json& x, const std::string& p) {
            if (x.is_boolean() && !x.get<bool>()) {
                e.tethers.reset();
                return;
            }
            if (!x.is_object())
                formatError(p, std::string("must be an object ({} or {\"slack\": 0.1}) or false, got ") + jsonTypeName(x));
            checkKeys(x, p, {"slack"});
            TetherSettings t;
            opt(x, p, "slack", [&](const Json& y, const std::string& q) { t.slack = floatValue(y, q); });
            if (const SettingCheck issue = t.check()) valueError(jsonChild(p, issue->key), issue->problem);
            e.tethers = t;
        });

        // A vertex is held by at most one pin: fixed and moved at once is a contradiction.
        std::map<std::uint32_t, std::string> owner;
        const auto claim = [&](const std::vector<std::uint32_t>& verts, const std::string& p) {
            for (const std::uint32_t i : verts) {
                const auto [it, fresh] = owner.emplace(i, p);
                if (!fresh) valueError(p, "vertex " + std::to_string(i) + " is already held by " + it->second);
            }
        };
        opt(v, path, "pins", [&](const Json& x, const std::string& p) {
            requireArray(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
                const std::string q = jsonChild(p, i);
                checkKeys(x[i], q, {"vertices", "grid_row", "grid_column"});
                PinDesc pin{selection(x[i], q, cloth)};
                claim(pin.vertices, q);
                e.pins.push_back(std::move(pin));
            }
        });
        opt(v, path, "kinematic_pins", [&](const Json& x, const std::string& p) {
            requireArray(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
                const std::string q = jsonChild(p, i);
                checkKeys(x[i], q, {"vertices", "grid_row", "grid_column", "keys"});
                KinematicPinDesc pin;
                pin.vertices = selection(x[i], q, cloth);
                pin.keys = keys(require(x[i], q, "keys"), jsonChild(q, "keys"), false);
                claim(pin.vertices, q);
                e.kinematicPins.push_back(std::move(pin));
            }
        });
        opt(v, path, "colliders", [&](const Json& x, const std::string& p) {
            requireArray(x, p);
            for (std::size_t i = 0; i < x.size(); ++i) {
                const std::string q = jsonChild(p, i);
                checkKeys(x[i], q, {"sdf", "thickness", "friction", "static_friction", "dynamic_friction", "contacts",
                                    "response", "search", "margin", "max_contacts", "element_slack", "motion",
                                    "interpolation", "read_path",
                                    "far_field", "grid", "max_depenetration_speed"});
                ColliderDesc c;
                c.shape = colliderShape(require(x[i], q, "sdf"), jsonChild(q, "sdf"));
                if (x[i]["sdf"].contains("sample")) c.sample = colliderSample(x[i]["sdf"]["sample"], jsonChild(jsonChild(q, "sdf"), "sample"));
                ColliderSettings& cs = c.settings;
                ContactDetectSettings& cd = cs.detect;
                cd.thickness = mat.thicknessM;
                cs.staticFriction = cs.dynamicFriction = mat.friction;
                opt(x[i], q, "thickness", [&](const Json& y, const std::string& r) { cd.thickness = floatValue(y, r); });
                // "friction" sets both coefficients; the specific keys override it (read after it).
                opt(x[i], q, "friction", [&](const Json& y, const std::string& r) {
                    cs.staticFriction = cs.dynamicFriction = floatValue(y, r);
                    // Both coefficients' check, reported at the key that set them (the
                    // specific keys may override them afterwards).
                    if (const SettingCheck issue = checkNonNegative("friction", cs.staticFriction)) valueError(r, issue->problem);
                });
                opt(x[i], q, "static_friction", [&](const Json& y, const std::string& r) { cs.staticFriction = floatValue(y, r); });
                opt(x[i], q, "dynamic_friction", [&](const Json& y, const std::string& r) { cs.dynamicFriction = floatValue(y, r); });
                opt(x[i], q, "contacts", [&](const Json& y, const std::string& r) {
                    cd.set = enumValue<ContactSet>(y, r, {{"vertex", ContactSet::Vertex},
                                                          {"vertex+edge", ContactSet::VertexEdge},
                                                          {"vertex+edge+face", ContactSet::VertexEdgeFace}});
                });
                opt(x[i], q, "response", [&](const Json& y, const std::string& r) {
                    cs.response = enumValue<ContactResponse>(y, r, {{"pbd", ContactResponse::Pbd},
                                                                    {"velocity", ContactResponse::Velocity},
                                                                    {"split", ContactResponse::Split}});
                });
                opt(x[i], q, "search", [&](const Json& y, const std::string& r) {
                    colliderSearch(y, r, cd);
                    if (y.contains("optimizer")) c.fileKnobs.optimizer = cd.search.optimizer;
                    if (y.contains("iterations")) c.fileKnobs.iterations = cd.search.iterations;
                    if (y.contains("culling")) c.fileKnobs.culling = cd.culling;
                });
                if (x[i].contains("contacts")) c.fileKnobs.contacts = cd.set;
                if (x[i].contains("response")) c.fileKnobs.response = cs.response;
                opt(x[i], q, "interpolation", [&](const Json& y, const std::string& r) {
                    auto* vdb = std::get_if<VdbColliderDesc>(&c.shape);
                    const SdfInterpolation m = enumValue<SdfInterpolation>(
                        y, r, {{"trilinear", SdfInterpolation::Trilinear},
                               {"triquadratic", SdfInterpolation::TriquadraticBSpline}});
                    if (!vdb && !c.sample)
                        valueError(r, "applies to vdb and sampled colliders only (analytic shapes are exact)");
                    if (vdb) vdb->interpolation = m;
                    else c.sample->interpolation = m;
                });
                opt(x[i], q, "grid", [&](const Json& y, const std::string& r) {
                    auto* vdb = std::get_if<VdbColliderDesc>(&c.shape);
                    const std::string name = string(y, r);
                    if (!vdb) valueError(r, "applies to vdb colliders only (it names a grid of the .vdb file)");
                    if (name.empty()) valueError(r, "must not be empty (leave it out for the file's first level set)");
                    vdb->gridName = name;
                });
                opt(x[i], q, "far_field", [&](const Json& y, const std::string& r) {
                    auto* vdb = std::get_if<VdbColliderDesc>(&c.shape);
                    const bool on = boolean(y, r);
                    if (!vdb) valueError(r, "applies to vdb colliders only (analytic shapes are exact everywhere)");
                    vdb->farField = on;
                });
                opt(x[i], q, "margin", [&](const Json& y, const std::string& r) { cd.margin = floatValue(y, r); });
                opt(x[i], q, "max_depenetration_speed", [&](const Json& y, const std::string& r) {
                    cs.maxDepenetrationSpeed = floatValue(y, r);
                });
                opt(x[i], q, "max_contacts", [&](const Json& y, const std::string& r) {
                    cd.maxContacts = std::size_t(integer(y, r, 0, kMaxContactsLimit));
                });
                opt(x[i], q, "element_slack", [&](const Json& y, const std::string& r) { cd.elementSlack = floatValue(y, r); });
                opt(x[i], q, "read_path", [&](const Json& y, const std::string& r) {
                    auto* vdb = std::get_if<VdbColliderDesc>(&c.shape);
                    const VdbReadPath m = enumValue<VdbReadPath>(
                        y, r, {{"nanovdb", VdbReadPath::NanoVdb}, {"openvdb", VdbReadPath::OpenVdb}});
                    if (!vdb && !c.sample)
                        valueError(r, "applies to vdb and sampled colliders only (analytic shapes read no grid)");
                    if (vdb) vdb->readPath = m;
                    else c.sample->readPath = m;
                });
                opt(x[i], q, "motion", [&](const Json& y, const std::string& r) {
                    checkKeys(y, r, {"keys", "pivot", "interpolation", "rotation"});
                    c.motion = keys(require(y, r, "keys"), jsonChild(r, "keys"), true);
                    RigidTrackSettings& ms = c.motionSettings;
                    opt(y, r, "pivot", [&](const Json& z, const std::string& u) { ms.pivot = vec3(z, u); });
                    opt(y, r, "interpolation", [&](const Json& z, const std::string& u) {
                        ms.interpolation = enumValue<KeyInterpolation>(
                            z, u, {{"linear", KeyInterpolation::Linear}, {"catmull-rom", KeyInterpolation::CatmullRom}});
                    });
                    opt(y, r, "rotation", [&](const Json& z, const std::string& u) {
                        ms.rotation = enumValue<RotationInterpolation>(
                            z, u, {{"slerp", RotationInterpolation::Slerp}, {"euler", RotationInterpolation::Euler}});
                    });
                });
                if (const SettingCheck issue = cs.check()) valueError(jsonChild(q, issue->key), issue->problem);
                e.colliders.push_back(std::move(c));
            }
        });
        return e;
    }

    OutputDesc output(const Json& v, const std::string& path) const
    {
        checkKeys(v, path, {"format", "every", "start_frame", "checkpoint_every"});
        OutputDesc o;
        opt(v, path, "format", [&](const Json& x, const std::string& p) {
            o.format = enumValue<OutputFormat>(x, p, {{"obj", OutputFormat::Obj}, {"ply", OutputFormat::Ply}});
        });
        opt(v, path, "every", [&](const Json& x, const std::string& p) { o.every = int(integer(x, p, 1, kMaxFrames)); });
        opt(v, path, "start_frame", [&](const Json& x, const std::string& p) { o.startFrame = int(integer(x, p, 0, kMaxFrames)); });
        opt(v, path, "checkpoint_every",
            [&](const Json& x, const std::string& p) { o.checkpointEvery = int(integer(x, p, 0, kMaxFrames)); });
        return o;
    }

    MetricsDesc metrics(const Json& v, const std::string& path, const SceneDesc& s) const
    {
        checkKeys(v, path, {"jitter"});
        MetricsDesc m;
        opt(v, path, "jitter", [&](const Json& x, const std::string& p) {
            checkKeys(x, p, {"collider", "vertex", "start", "contact_distance"});
            const std::size_t colliders = s.effects.colliders.size();
            if (colliders == 0) valueError(p, "needs a collider to measure against (effects.colliders is empty)");
            JitterMetricDesc j;
            opt(x, p, "collider", [&](const Json& y, const std::string& q) {
                j.collider = std::size_t(integer(y, q, 0, (long long)colliders - 1));
            });
            const std::string vp = jsonChild(p, "vertex");
            const Json& vertex = require(x, p, "vertex");
            if (vertex.is_object()) {
                checkKeys(vertex, vp, {"grid_row", "grid_column"});
                if (!s.cloth.rectangle) valueError(vp, "grid_row/grid_column need a rectangle cloth (give an index for a mesh)");
                const int rows = s.cloth.rectangle->rows, cols = s.cloth.rectangle->columns;
                const int r = int(integer(require(vertex, vp, "grid_row"), jsonChild(vp, "grid_row"), 0, rows - 1));
                const int c = int(integer(require(vertex, vp, "grid_column"), jsonChild(vp, "grid_column"), 0, cols - 1));
                j.vertex = std::uint32_t(r * cols + c);
            } else if (vertex.is_number_integer()) {
                const std::size_t n = s.cloth.knownVertexCount();
                if (n && vertex.get<long long>() >= (long long)n)
                    valueError(vp, "vertex " + std::to_string(vertex.get<long long>()) + " out of range: the cloth has " +
                                       std::to_string(n) + " vertices");
                j.vertex = std::uint32_t(integer(vertex, vp, 0, n ? (long long)n - 1 : (long long)UINT32_MAX));
            } else {
                formatError(vp, std::string("must be a vertex index or {\"grid_row\": r, \"grid_column\": c}, got ") +
                                    jsonTypeName(vertex));
            }
            opt(x, p, "start", [&](const Json& y, const std::string& q) {
                j.startS = number(y, q);
                if (j.startS < 0.0) valueError(q, "must be >= 0 s, got " + formatNumber(j.startS));
            });
            opt(x, p, "contact_distance", [&](const Json& y, const std::string& q) { j.contactDistanceM = nonNegative(y, q); });
            m.jitter = j;
        });
        return m;
    }

    SceneDesc scene(const Json& root) const
    {
        if (!root.is_object()) formatError("", std::string("a scene must be a JSON object, got ") + jsonTypeName(root));
        checkKeys(root, "", {"version", "description", "frame_rate", "frames", "substeps", "cloth", "material", "effects", "output",
                            "metrics", "quality"});
        SceneDesc s;
        s.sourceName = source();
        s.baseDir = baseDir();
        opt(root, "", "version", [&](const Json& x, const std::string& p) {
            const long long v = integer(x, p, 0, 1'000'000);
            if (v != kSceneFormatVersion)
                valueError(p, "unsupported format version " + std::to_string(v) + " (this parser reads version " +
                                  std::to_string(kSceneFormatVersion) + ")");
        });
        opt(root, "", "description", [&](const Json& x, const std::string& p) { s.description = string(x, p); });
        opt(root, "", "frame_rate", [&](const Json& x, const std::string& p) {
            s.frameRateHz = number(x, p);
            if (!(s.frameRateHz > 0.0) || s.frameRateHz > kMaxFrameRate)
                valueError(p, "must be in (0, " + formatNumber(kMaxFrameRate) + "] Hz, got " + formatNumber(s.frameRateHz));
        });
        opt(root, "", "frames", [&](const Json& x, const std::string& p) { s.frames = int(integer(x, p, 1, kMaxFrames)); });
        opt(root, "", "substeps", [&](const Json& x, const std::string& p) { s.substeps = int(integer(x, p, 1, kMaxSubsteps)); });
        if (root.contains("substeps")) s.fileSubsteps = s.substeps;
        else
            s.substeps = int(std::min<double>(kMaxSubsteps, std::max(1.0, std::ceil(s.frameDtS() / kDefaultSubstepS - 1e-9))));
        s.cloth = cloth(require(root, "", "cloth"), "cloth");
        s.material.bending = defaultBending(s.cloth);
        opt(root, "", "material", [&](const Json& x, const std::string& p) { s.material = material(x, p, s.cloth); });
        opt(root, "", "effects", [&](const Json& x, const std::string& p) { s.effects = effects(x, p, s.cloth, s.material); });
        opt(root, "", "output", [&](const Json& x, const std::string& p) { s.output = output(x, p); });
        opt(root, "", "metrics", [&](const Json& x, const std::string& p) { s.metrics = metrics(x, p, s); });
        opt(root, "", "quality", [&](const Json& x, const std::string& p) {
            applyQualityPreset(s, enumValue<QualityPreset>(x, p, {{"draft", QualityPreset::Draft},
                                                                  {"production", QualityPreset::Production},
                                                                  {"hero", QualityPreset::Hero}}));
        });
        s.files = files();
        return s;
    }

};




} // namespace

SceneDesc parseScene(const std::string& jsonText, const std::string& baseDir, const std::string& sourceName)
{
    if (jsonText.size() > kSceneMaxFileBytes)
        throw FormatError(sourceName + ": " + std::to_string(jsonText.size()) + " bytes, more than the scene limit of " +
                          std::to_string(kSceneMaxFileBytes));
    const Json root = parseJsonDocument(jsonText, sourceName, kSceneMaxDepth);
    return Parser(sourceName, baseDir).scene(root);
}

SceneDesc loadScene(const std::string& path)
{
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw IoError(path + ": scene file not found");
    const auto size = fs::file_size(path, ec);
    if (ec) throw IoError(path + ": cannot read: " + ec.message());
    if (size > kSceneMaxFileBytes)
        throw FormatError(path + ": " + std::to_string(size) + " bytes, more than the scene limit of " +
                          std::to_string(kSceneMaxFileBytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw IoError(path + ": read failed");
    const fs::path parent = fs::path(path).parent_path();
    return parseScene(ss.str(), parent.empty() ? std::string(".") : parent.string(), path);
}

namespace {
std::string v3(const Vec3f& v) { return "[" + formatNumber(v.x) + ", " + formatNumber(v.y) + ", " + formatNumber(v.z) + "]"; }
std::string keysText(const std::vector<MotionKey>& keys, bool rot)
{
    std::string s = std::to_string(keys.size()) + " key(s), t = " + formatNumber(keys.front().timeS) + " .. " + formatNumber(keys.back().timeS) +
                    " s, final translate " + v3(keys.back().translateM) + " m";
    if (rot) s += ", rotate " + v3(keys.back().rotateDeg) + " deg";
    return s;
}
} // namespace

std::string describeScene(const SceneDesc& s)
{
    std::ostringstream o;
    o << "scene " << s.sourceName << ": " << s.frames << " frames at " << formatNumber(s.frameRateHz) << " Hz ("
      << formatNumber(s.durationS()) << " s), " << s.substeps << " substeps of " << formatNumber(s.substepDtS()) << " s\n";
    if (s.cloth.rectangle) {
        const auto& r = *s.cloth.rectangle;
        o << "cloth: rectangle " << formatNumber(r.width) << " x " << formatNumber(r.height) << " m, " << r.columns << " x " << r.rows
          << " vertices, center " << v3(r.center) << " m\n";
    } else if (s.cloth.mesh) {
        o << "cloth: mesh " << s.cloth.mesh->path << ", scale " << formatNumber(s.cloth.mesh->scale) << ", translate "
          << v3(s.cloth.mesh->translate) << " m\n";
    }
    const auto& m = s.material;
    o << "material: density " << formatNumber(m.densityKgPerM2) << " kg/m^2, thickness " << formatNumber(m.thicknessM) << " m, friction "
      << formatNumber(m.friction) << "\n";
    const auto& e = s.effects;
    if (e.gravity) o << "gravity: " << v3(e.gravity->accelerationMPerS2) << " m/s^2\n";
    if (e.damping) o << "damping: " << formatNumber(e.damping->coefficientPerS) << " 1/s\n";
    if (e.wind)
        o << "wind: " << v3(e.wind->velocityMPerS) << " m/s, drag " << formatNumber(e.wind->drag) << ", lift " << formatNumber(e.wind->lift)
          << ", air " << formatNumber(e.wind->airDensityKgPerM3) << " kg/m^3\n";
    if (e.stretch)
        o << "stretch: compliance " << formatNumber(e.stretch->compliance) << " m/N, " << e.stretch->iterations << " iterations, "
          << (e.stretch->strainLimit ? "strain limit " + formatNumber(*e.stretch->strainLimit) : std::string("no strain limit")) << "\n";
    if (e.shear) o << "shear: compliance " << formatNumber(e.shear->compliance) << " m/N, " << e.shear->iterations << " iterations\n";
    if (e.bending) o << "bending: " << toString(e.bending->model) << ", compliance " << formatNumber(e.bending->compliance) << " 1/(N m)\n";
    for (const auto& p : e.pins) o << "pin: " << p.vertices.size() << " vertices\n";
    for (const auto& p : e.kinematicPins) o << "kinematic pin: " << p.vertices.size() << " vertices, " << keysText(p.keys, false) << "\n";
    if (buildsTethers(e))
        o << "tethers: to the nearest pin, slack " << formatNumber(e.tethers->slack) << "\n";
    for (const auto& c : e.colliders) {
        o << "collider: ";
        std::visit(
            [&](const auto& d) {
                using T = std::decay_t<decltype(d)>;
                if constexpr (std::is_same_v<T, VdbColliderDesc>) {
                    o << "vdb " << d.path;
                    if (!d.gridName.empty()) o << " (grid \"" << d.gridName << "\")";
                }
                else if constexpr (std::is_same_v<T, PlaneColliderDesc>) o << "plane normal " << v3(d.normal) << ", offset " << formatNumber(d.offsetM) << " m";
                else if constexpr (std::is_same_v<T, SphereColliderDesc>) o << "sphere center " << v3(d.centerM) << " m, radius " << formatNumber(d.radiusM) << " m";
                else if constexpr (std::is_same_v<T, BoxColliderDesc>)
                    o << "box center " << v3(d.centerM) << " m, half extents " << v3(d.halfExtentsM) << " m, rounding " << formatNumber(d.roundingM) << " m";
                else if constexpr (std::is_same_v<T, CapsuleColliderDesc>)
                    o << "capsule " << v3(d.aM) << " - " << v3(d.bM) << " m, radius " << formatNumber(d.radiusM) << " m";
                else if constexpr (std::is_same_v<T, ConeColliderDesc>)
                    o << "cone base " << v3(d.baseM) << " m, apex " << v3(d.apexM) << " m, base radius " << formatNumber(d.baseRadiusM) << " m";
                else if constexpr (std::is_same_v<T, TorusColliderDesc>)
                    o << "torus center " << v3(d.centerM) << " m, radii " << formatNumber(d.majorRadiusM) << " / " << formatNumber(d.minorRadiusM) << " m";
                else o << "union of " << d.members.size() << " shapes";
            },
            c.shape);
        if (c.sample) o << ", sampled at " << formatNumber(c.sample->voxelSizeM) << " m voxels";
        o << ", thickness " << formatNumber(c.settings.detect.thickness) << " m, friction ";
        if (c.settings.staticFriction == c.settings.dynamicFriction) o << formatNumber(c.settings.staticFriction);
        else o << "static " << formatNumber(c.settings.staticFriction) << " / dynamic " << formatNumber(c.settings.dynamicFriction);
        o << ", contacts " << toString(c.settings.detect.set) << ", response " << toString(c.settings.response);
        if (c.settings.detect.set != ContactSet::Vertex)
            o << ", search " << toString(c.settings.detect.search.optimizer) << " (" << c.settings.detect.search.iterations << " iterations, step "
              << formatNumber(c.settings.detect.search.stepSize) << ", tolerance " << formatNumber(c.settings.detect.search.tolerance) << ", culling "
              << (c.settings.detect.culling ? "on" : "off") << ", warm start " << (c.settings.detect.warmStart ? (c.settings.detect.reuseSearches ? "on, reuse on" : "on, reuse off") : "off") << ")";
        o << ", margin " << formatNumber(c.settings.detect.margin) << " m, max contacts ";
        if (c.settings.detect.maxContacts) o << c.settings.detect.maxContacts;
        else o << "unlimited";
        if (c.settings.detect.set != ContactSet::Vertex) o << ", element slack " << formatNumber(c.settings.detect.elementSlack);
        if (c.settings.response != ContactResponse::Velocity && c.settings.maxDepenetrationSpeed != ColliderSettings{}.maxDepenetrationSpeed)
            o << ", max depenetration speed " << formatNumber(c.settings.maxDepenetrationSpeed) << " m/s";
        if (!c.motion.empty())
            o << ", moving: " << keysText(c.motion, true) << ", " << toString(c.motionSettings.interpolation) << ", rotation "
              << toString(c.motionSettings.rotation) << ", pivot " << v3(c.motionSettings.pivot) << " m";
        o << "\n";
    }
    o << "output: " << toString(s.output.format) << " every " << s.output.every << " frame(s)\n";
    if (s.metrics.jitter) {
        const auto& j = *s.metrics.jitter;
        o << "metrics: jitter against collider " << j.collider << ", traced vertex " << j.vertex << ", measured from "
          << formatNumber(j.startS) << " s, contact distance ";
        if (j.contactDistanceM) o << formatNumber(*j.contactDistanceM) << " m\n";
        else o << "= thickness\n";
    }
    return o.str();
}

} // namespace sdfcloth
