// Scene files: one JSON document that names a cloth, its material, the effects that act on it
// (gravity, wind, pins, colliders, ...) and how often to write frames. docs/scene-format.md is
// the reference for every key.
//
// Parsing is strict: an unknown key, a wrong type, a non-finite or out-of-range number, a
// missing required key or a missing referenced file is an error whose message names the file
// and the key path, e.g. "scene.json: effects.colliders[1].thickness: must be > 0".
//
// SceneDesc is plain data with every default filled in, all units SI (m, s, kg). An effect the
// file does not name is absent here (an empty std::optional or vector), so a builder constructs
// only what the scene asks for.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/contact/response.h>
#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/sim/bending.h>
#include <sdfcloth/sim/collider.h>
#include <sdfcloth/sim/stretch.h>
#include <sdfcloth/sim/tethers.h>
#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace sdfcloth {

/// Scene files larger than this are refused before parsing (hostile or mistaken input).
constexpr std::size_t kSceneMaxFileBytes = 16u << 20; // 16 MiB
/// Objects and arrays nested deeper than this are refused while parsing.
constexpr int kSceneMaxDepth = 64;
/// The only value of the optional top-level "version" key this parser understands.
constexpr int kSceneFormatVersion = 1;

/// A cloth read from a triangle mesh file (any format loadMesh() reads).
struct MeshClothDesc {
    std::string path;            ///< resolved against the scene file's folder; exists
    Vec3f translate{0.f, 0.f, 0.f}; ///< m, applied after scale
    float scale = 1.f;           ///< uniform, > 0
};

/// Exactly one of rectangle and mesh is set.
struct ClothDesc {
    std::optional<RectangleSettings> rectangle;
    std::optional<MeshClothDesc> mesh;
    /// Vertex count when it is known without reading a file (rectangle: rows * columns), else 0.
    std::size_t knownVertexCount() const;
};

// BendingModel (Dihedral, Isometric) is the solver's own enum, from sim/bending.h.
/// "dihedral", "isometric".
const char* toString(BendingModel m);

/// material.point_masses[i]: mass added to each selected vertex (a button, a weight).
struct PointMassDesc {
    std::vector<std::uint32_t> vertices; ///< resolved (grid_row/grid_column expanded), unique
    float massKg = 0.f;                  ///< kg added to each of them, > 0
};

/// Properties of the cloth itself; the per-effect values default to these.
struct MaterialDesc {
    float densityKgPerM2 = 0.1f;     ///< areal density, kg/m^2, > 0
    float stretchCompliance = 1e-8f; ///< m/N, >= 0 (0: inextensible)
    float shearCompliance = 1e-6f;   ///< m/N, >= 0
    float bendCompliance = 1e-2f;    ///< 1/(N m), >= 0
    /// Unset in the file: isometric for a rectangle cloth (flat at rest, where Bergou's constant
    /// matrix holds; conservative and cheaper), dihedral for a mesh cloth (any rest shape).
    /// docs/method.md, "Bending".
    BendingModel bending = BendingModel::Dihedral;
    float dampingPerS = 0.f;         ///< 1/s, >= 0: default of effects.damping.coefficient
    float thicknessM = 0.005f;       ///< m, > 0: default contact distance of colliders
    float friction = 0.3f;           ///< Coulomb coefficient, >= 0: default of colliders' static
                                     ///< and dynamic friction
    std::vector<PointMassDesc> pointMasses; ///< added to the lumped masses, in file order
};

struct GravityDesc {
    Vec3f accelerationMPerS2{0.f, -9.81f, 0.f};
};

/// Velocity damping v *= exp(-coefficient * h) per substep.
struct DampingDesc {
    float coefficientPerS = 0.f; ///< 1/s, >= 0
};

/// Aerodynamic drag and lift per triangle against a uniform wind.
struct WindDesc {
    Vec3f velocityMPerS{0.f, 0.f, 0.f};
    float drag = 1.f;                  ///< dimensionless coefficient, >= 0
    float lift = 0.f;                  ///< dimensionless coefficient, >= 0
    float airDensityKgPerM3 = 1.2f;    ///< kg/m^3, > 0
};

/// The longest substep a scene gets when it does not set "substeps", s: substeps =
/// ceil(frame time / this), 20 at 100 Hz, 84 at 24 Hz (docs/method.md, "Substeps": one XPBD
/// iteration per substep leaves a hanging cloth stretched by ~h^2).
constexpr double kDefaultSubstepS = 1.0 / 2000.0;

/// Gauss-Seidel sweeps per substep of stretch and of shear (DistanceEffect) unless the scene
/// sets "iterations" (docs/method.md, "Substeps").
constexpr int kDefaultStretchIterations = 4;
constexpr int kMaxStretchIterations = 100;

/// The largest edge strain a cloth with stretch keeps unless the scene sets "strain_limit"
/// (a fraction; StrainLimitEffect, docs/method.md "Strain limit"), and the largest it may set.
constexpr float kDefaultStrainLimit = 0.08f;
constexpr float kMaxStrainLimit = 10.f;

struct StretchDesc {
    float compliance = 0.f; ///< m/N, >= 0 (from material.stretch_compliance unless given)
    int iterations = kDefaultStretchIterations; ///< sweeps per substep, 1 .. kMaxStretchIterations
    DistanceSolver solver = kDefaultDistanceSolver; ///< stretch's and the strain limit's (docs/method.md, "Stretch solve")
    /// Largest edge strain (fraction, (0, kMaxStrainLimit]) held after the colliders; none: off.
    std::optional<float> strainLimit = kDefaultStrainLimit;
};
struct ShearDesc {
    float compliance = 0.f; ///< m/N, >= 0 (from material.shear_compliance unless given)
    int iterations = kDefaultStretchIterations; ///< sweeps per substep, 1 .. kMaxStretchIterations
    DistanceSolver solver = kDefaultDistanceSolver;
};
struct BendingDesc {
    float compliance = 0.f;                      ///< 1/(N m), >= 0
    BendingModel model = BendingModel::Dihedral; ///< from material.bending unless given
};

/// One key of a piecewise-linear motion. Times strictly increase along a key list; before the
/// first key the motion holds the first key's value, after the last the last key's.
struct MotionKey {
    double timeS = 0.0;             ///< s, >= 0
    Vec3f translateM{0.f, 0.f, 0.f};///< m, offset from the rest pose
    Vec3f rotateDeg{0.f, 0.f, 0.f}; ///< degrees about x, then y, then z (colliders only)
};

/// Vertices held where they are (invMass = 0).
struct PinDesc {
    std::vector<std::uint32_t> vertices; ///< resolved (grid_row/grid_column expanded), unique
};

/// Vertices moved along a key-framed path from their rest positions.
struct KinematicPinDesc {
    std::vector<std::uint32_t> vertices;
    std::vector<MotionKey> keys; ///< non-empty; rotateDeg is always 0
};

struct VdbColliderDesc {
    std::string path; ///< a .vdb level set, resolved against the scene file's folder; exists
    /// The collider's "grid" key: the level set's name in a file of several grids; empty: the
    /// file's first float grid by name, level sets first (readFloatGrid).
    std::string gridName;
    /// The collider's "interpolation" key ("trilinear", "triquadratic"; VdbSdfSettings).
    SdfInterpolation interpolation = SdfInterpolation::TriquadraticBSpline;
    /// The collider's "read_path" key ("nanovdb", "openvdb"; VdbSdfSettings::readPath).
    VdbReadPath readPath = VdbReadPath::NanoVdb;
    /// The collider's "far_field" key (VdbSdfSettings::farField): recover points deeper
    /// inside than the band.
    bool farField = true;
};
struct PlaneColliderDesc {
    Vec3f normal{0.f, 1.f, 0.f}; ///< non-zero (normalised by PlaneSdf)
    float offsetM = 0.f;         ///< solid where dot(normal, p) < offset
};
struct SphereColliderDesc {
    Vec3f centerM{0.f, 0.f, 0.f};
    float radiusM = 0.f; ///< > 0
};
struct BoxColliderDesc {
    Vec3f centerM{0.f, 0.f, 0.f};
    Vec3f halfExtentsM{0.f, 0.f, 0.f}; ///< each > 0
    float roundingM = 0.f;             ///< in [0, min half extent]; 0: sharp edges
};
struct CapsuleColliderDesc {
    Vec3f aM{0.f, 0.f, 0.f}, bM{0.f, 0.f, 0.f};
    float radiusM = 0.f; ///< > 0
};
struct TorusColliderDesc {
    Vec3f centerM{0.f, 0.f, 0.f};
    float majorRadiusM = 0.f, minorRadiusM = 0.f; ///< each > 0
};
/// Solid right circular cone (ConeSdf): a disk of radius baseRadiusM at baseM narrowing to a
/// point at apexM.
struct ConeColliderDesc {
    Vec3f baseM{0.f, 0.f, 0.f}, apexM{0.f, 0.f, 0.f}; ///< apex != base
    float baseRadiusM = 0.f;                          ///< > 0
};
/// One member of a union: any analytic shape.
using AnalyticShapeDesc = std::variant<PlaneColliderDesc, SphereColliderDesc, BoxColliderDesc,
                                       CapsuleColliderDesc, TorusColliderDesc, ConeColliderDesc>;
/// The union of analytic shapes ("union": [...]): phi = min over members (exact outside, a
/// bound inside where members overlap). Sampled into one grid it puts two surfaces into one
/// field, which is what a narrow gap or slot needs to test (|grad phi| -> 0 between them).
struct UnionColliderDesc {
    std::vector<AnalyticShapeDesc> members; ///< 2 .. kMaxUnionMembers
};
/// Members a union may have (typo and hostile-input guard).
constexpr std::size_t kMaxUnionMembers = 256;
using ColliderShape = std::variant<VdbColliderDesc, PlaneColliderDesc, SphereColliderDesc,
                                   BoxColliderDesc, CapsuleColliderDesc, TorusColliderDesc,
                                   ConeColliderDesc, UnionColliderDesc>;

/// "sdf": {<analytic shape>, "sample": {...}}: the exact shape sampled into a narrow-band
/// level set (bake/bake.h sampleSdfLevelSet) when the simulation is built, and read like a
/// baked .vdb: any resolution without a bake, with the exact shape known beside it.
struct ColliderSampleDesc {
    float voxelSizeM = 0.f;     ///< m, > 0
    /// Band outside the surface, voxels, > 0; unset: 3, or as many more as reach half a voxel
    /// past the collider's contact shell (thickness + margin), as a baked grid is widened to.
    std::optional<float> exteriorVoxels;
    float interiorVoxels = 3.f; ///< band inside the surface, voxels, > 0
    /// Sampled box, m; unset: the shape's bounds (refused for unbounded shapes, e.g. a plane).
    /// The band is added around it either way.
    std::optional<BBox3f> region;
    SdfInterpolation interpolation = SdfInterpolation::TriquadraticBSpline; ///< the collider's "interpolation"
    VdbReadPath readPath = VdbReadPath::NanoVdb;                  ///< the collider's "read_path"
};

/// The collider knobs a quality preset sets, as an overlay: a set field replaces the value
/// under it, an unset one leaves it (overlay()). A preset's are all set; a scene file's are
/// the keys it has.
struct ColliderQualityKnobs {
    std::optional<ContactSet> contacts;        ///< "contacts"
    std::optional<ContactResponse> response;   ///< "response"
    std::optional<ContactOptimizer> optimizer; ///< "search.optimizer"
    std::optional<int> iterations;             ///< "search.iterations"
    std::optional<bool> culling;               ///< "search.culling"
};
/// Writes each set field of `k` into `s`.
void overlay(ColliderSettings& s, const ColliderQualityKnobs& k);

struct ColliderDesc {
    ColliderShape shape;
    std::optional<ColliderSampleDesc> sample; ///< set: an analytic shape read from a sampled grid
    /// The quality knobs the scene file set itself, with their values (filled by the parser;
    /// empty for a desc built in code): a preset goes under them (applyQualityPreset).
    ColliderQualityKnobs fileKnobs;
    /// The collider's keys ("thickness", "friction", "static_friction", "dynamic_friction",
    /// "contacts", "response", "search", "margin", "max_contacts", "element_slack",
    /// "max_depenetration_speed"), checked by ColliderSettings::check(). The parser starts the
    /// thickness and both friction coefficients from the material ("friction" sets both, the
    /// specific keys override it); motion and label are made by the build.
    ColliderSettings settings;
    /// Rigid motion of the collider (empty: static), and how it interpolates between its keys
    /// ("motion": "keys", "pivot", "interpolation", "rotation").
    std::vector<MotionKey> motion;
    RigidTrackSettings motionSettings;
};

/// The effects the scene asks for. Absent means not built.
struct EffectsDesc {
    std::optional<GravityDesc> gravity;
    std::optional<DampingDesc> damping;
    std::optional<WindDesc> wind;
    std::optional<StretchDesc> stretch;
    std::optional<ShearDesc> shear; ///< rectangle cloths only (quad diagonals)
    std::optional<BendingDesc> bending;
    std::vector<PinDesc> pins;
    std::vector<KinematicPinDesc> kinematicPins;
    /// The "tethers" key: every free vertex kept within (1 + slack) of its rest path length
    /// from the nearest pinned vertex (sim/tethers.h). Off unless the scene names it ({} or
    /// {"slack": s}; `false` is the same as absent); built where the scene has pins and a
    /// stretch effect (a cloth without stretch falls freely).
    std::optional<TetherSettings> tethers;
    std::vector<ColliderDesc> colliders;
};

/// Whether the build makes the tether effect: tethers on, a stretch effect, and some pin.
inline bool buildsTethers(const EffectsDesc& e)
{
    return e.tethers && e.stretch && !(e.pins.empty() && e.kinematicPins.empty());
}

struct OutputDesc {
    OutputFormat format = OutputFormat::Obj;
    int every = 1; ///< write every n-th frame, >= 1
    /// The number the rest state's frame file carries, >= 0: frame k of the run is written as
    /// frame.<startFrame + k> (a shot's first frame, e.g. 1001). output.every counts run frames.
    int startFrame = 0;
    /// `sdfcloth simulate` writes checkpoint.bin (run/checkpoint.h) every n-th frame, >= 0
    /// (0: only at frame 0, on interrupt and at the end).
    int checkpointEvery = 10;
};

/// metrics.jitter: the paper's jitter measure (sim/jitter.h) against one collider.
struct JitterMetricDesc {
    std::size_t collider = 0;  ///< index into effects.colliders (default 0)
    std::uint32_t vertex = 0;  ///< traced vertex (an index, or {grid_row, grid_column} resolved)
    double startS = 0.0;       ///< s, >= 0: the summary window starts at this time
    std::optional<float> contactDistanceM; ///< m, >= 0: in contact when phi < thickness + this;
                                           ///< unset: the collider's thickness
};

/// Measurements the scene asks for beyond metrics.csv. Absent means not measured.
struct MetricsDesc {
    std::optional<JitterMetricDesc> jitter;
};

/// Quality presets ("quality" key, `sdfcloth simulate --quality`): the solver and contact knobs
/// set together, chosen from the measured accuracy-vs-time front (`sdfcloth bench accuracy`,
/// docs/benchmarks.md, "What accuracy costs"). A preset never changes a knob the scene file sets itself.
enum class QualityPreset { Draft, Production, Hero };
/// "draft", "production", "hero".
const char* toString(QualityPreset q);
/// Parses the names toString() gives; throws ValueError naming the bad value.
QualityPreset qualityPresetFromString(const std::string& s);

/// What a preset sets: the scene's substeps and, on every collider, contacts, search optimizer,
/// iterations and culling, and response. `contacts` is the set for colliders with features
/// sharper than the cloth (qualityContacts: smooth ones at the cloth's scale get vertex contacts).
struct QualitySettings {
    int substeps = 5;
    ContactSet contacts = ContactSet::VertexEdgeFace;
    ContactOptimizer optimizer = ContactOptimizer::ProjectedGradient;
    int iterations = 20;
    bool culling = true;
    ContactResponse response = ContactResponse::Split;
};
QualitySettings qualitySettings(QualityPreset q);

struct SceneDesc;
/// How deep, m, collider `c`'s solid can reach between the vertices of one cloth triangle that
/// all sit on the contact shell: the sagitta r^2 / (2 R) of the triangle's circumradius r over
/// the solid's smallest convex radius of curvature R (a plane: 0; a box without rounding, a
/// cone's tip: infinite; a .vdb grid: infinite, its shape is not known). Infinite for a mesh
/// cloth (its triangles are not known before it is read). Rectangle cloths: r is half the
/// cell diagonal.
float qualityElementSagitta(const SceneDesc& scene, const ColliderDesc& c);

/// The contact set preset `qs` gives collider `c`: vertex contacts where the solid is smooth at
/// the cloth's scale (qualityElementSagitta <= thickness / 4: vertices alone keep the cloth at
/// least 3/4 of the thickness off it, and edge and face contacts cost time for nothing:
/// docs/benchmarks.md "What accuracy costs", docs/method.md "Quality presets"), else qs.contacts.
ContactSet qualityContacts(const SceneDesc& scene, const ColliderDesc& c, const QualitySettings& qs);

struct SceneDesc {
    std::string sourceName;  ///< the name errors use (the path given to loadScene)
    std::string baseDir;     ///< where relative paths were resolved
    std::string description; ///< free text, "" when absent
    double frameRateHz = 100.0; ///< > 0; one frame step is 1 / frameRateHz seconds
    int frames = 100;           ///< >= 1
    int substeps = 20;          ///< >= 1, per frame (unset in the file: ceil(frame time / kDefaultSubstepS))
    ClothDesc cloth;
    MaterialDesc material;
    EffectsDesc effects;
    OutputDesc output;
    MetricsDesc metrics;
    /// The quality preset in force (the "quality" key, or applyQualityPreset), if any.
    std::optional<QualityPreset> quality;
    /// The file's "substeps" key, if it has one (filled by the parser): a preset goes under it.
    std::optional<int> fileSubsteps;
    /// Every file the scene references: its key path as written ("effects.colliders[0].sdf.vdb")
    /// and the path it resolved to, in reading order (filled by the parser).
    std::vector<std::pair<std::string, std::string>> files;

    double frameDtS() const { return 1.0 / frameRateHz; }
    double substepDtS() const { return 1.0 / (frameRateHz * substeps); }
    double durationS() const { return frames / frameRateHz; }
};

/// Reads and validates the scene file at `path`. Relative paths inside resolve against the
/// file's folder. Throws IoError (cannot read the scene or a file it references), FormatError
/// (not JSON, too large or too deep, unknown key, wrong type, missing key) or ValueError
/// (a number out of range, inconsistent values), the message "<path>: <key.path>: <what>".
SceneDesc loadScene(const std::string& path);

/// Same, from text. `baseDir` resolves relative paths ("" : the current directory);
/// `sourceName` starts every error message.
SceneDesc parseScene(const std::string& jsonText, const std::string& baseDir,
                     const std::string& sourceName);

/// Applies preset `q` to `scene` and sets scene.quality = q: the preset's knobs (substeps, and
/// each collider's ColliderQualityKnobs) replace the defaults, and by default (the scene's
/// "quality" key) the file's own keys (fileSubsteps, ColliderDesc::fileKnobs) go over them
/// again. With overrideFile (`simulate --quality`: the command line wins, as --frames does) the
/// preset's knobs replace the file's too. Applying a second preset replaces the first.
void applyQualityPreset(SceneDesc& scene, QualityPreset q, bool overrideFile = false);

/// A few lines summarising the scene: cloth, material and each effect with its units.
std::string describeScene(const SceneDesc& scene);

} // namespace sdfcloth
