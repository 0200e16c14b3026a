// Contact detection: which cloth vertices, edges and faces touch a collider's thickness shell,
// and where (method.md section 1). The result is a ContactBuffer in a fixed order, the same at
// any thread count.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/contact/closest_point.h>
#include <sdfcloth/sdf/sdf.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/util/vec.h>

#include <array>
#include <atomic>
#include <memory>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sdfcloth {

/// The elements that make contacts. Each set contains the one before it.
enum class ContactSet { Vertex, VertexEdge, VertexEdgeFace };
/// "vertex", "vertex+edge", "vertex+edge+face".
const char* toString(ContactSet s);

enum class ContactKind : std::uint8_t { Vertex = 0, Edge = 1, Face = 2 };

/// How a collider finds contacts: which elements, how their closest points are searched, and
/// the shell they must keep out of. The one settings type of these knobs: the collider
/// (sim/collider.h) and the scene (scene/scene.h, the collider's keys of the same names) nest
/// it.
struct ContactDetectSettings {
    /// Which elements make contacts ("contacts").
    ContactSet set = ContactSet::VertexEdgeFace;
    /// How the closest point inside edges and faces is found ("search").
    ClosestPointSettings search;
    /// Skip edges and faces that cannot reach the thickness shell: their bounding sphere, or
    /// the grid's value floor over their box, shows it ("search.culling"). Exact: a culled
    /// element has no point below the shell.
    bool culling = true;
    /// Each edge's and face's search also starts from where its search ended at the previous
    /// detection (closestPointOnTriangle's warmStart; the detector keeps 3 weights and a flag
    /// per element; "search.warm_start"). The cloth moves little between detections, so a
    /// search that stopped short of a tip or an edge of the solid goes on from there and
    /// follows it; a cold search starts again from the corners and centroid every time.
    bool warmStart = true;
    /// With warmStart, a search that converged with the element above the shell by a gap g
    /// stands, and is not run again, while no corner moves farther than g /
    /// Sdf::gradientBound() from where it was (phi falls no faster along any point's path;
    /// "search.reuse"; the detector keeps 3 positions and a distance per element). An element
    /// resting near the surface without touching it then costs three distance tests a
    /// detection, not a search. Where the search found the element's lowest point, the
    /// contacts are those of searching again.
    bool reuseSearches = true;
    /// Distance the cloth keeps from the surface, m (>= 0; "thickness"): a contact is an
    /// element point with phi < thickness + margin.
    float thickness = 0.005f;
    /// Speculative distance, m (>= 0; "margin"): elements within thickness + margin are
    /// contact candidates. Only the split response uses candidates above the shell (a point
    /// about to cross it this substep is slowed to land on it); the collider passes 0 for the
    /// others.
    float margin = 0.f;
    /// Edges and faces make contacts below thickness * (1 - elementSlack) + margin
    /// (dimensionless, in [0, 1); "element_slack"), so they hold the cloth there instead of at
    /// the thickness. Over a smooth solid a flat triangle dips into the shell between its
    /// vertices by its sagitta (L^2 / 8R: 0.26 mm for 2.5 cm cells on a 0.3 m sphere); contacts
    /// there would lift the vertices off their own contacts every substep and fight them
    /// (measured: 20x the resting motion of vertex contacts alone). With the slack they engage
    /// only where the solid reaches in between the vertices by more than that (a rod, a box
    /// edge, a cone tip), and the true surface stays thickness * (1 - elementSlack) away.
    float elementSlack = 0.1f;
    /// An edge or face contact is kept only where its closest point lies strictly inside the
    /// element (every weight > this, dimensionless, in [0, 1/3)); at a corner or on a side, the
    /// vertex or edge contact of that corner or side already acts, and keeping both would push
    /// twice. It is also kept only where phi there is below the corners' phi interpolated
    /// linearly (the solid reaches in between the corners); on a flat solid the corners hold it.
    float interiorWeight = 1e-3f;
    /// Continuous collision for edges and faces (used when detect() is given the positions at
    /// the substep's start): an element that is not in contact at its end positions but whose
    /// corners moved more than the thickness is swept from its start to its end positions by
    /// conservative advancement of its closest point; where it first reaches the shell with
    /// that point inside it and below its corners (the same tests as a discrete contact), it
    /// makes a contact against the tangent plane there. A thin rod or a plate's edge that
    /// passes between the vertices within one substep would otherwise leave no trace. The
    /// collider sweeps vertices too, with the position responses (sim/collider.h).
    bool continuous = true;
    /// Contacts kept per detection (0: no limit; "max_contacts"). Beyond it, the rest (in
    /// buffer order) are dropped and counted in ContactBuffer::overflow.
    std::size_t maxContacts = 0;

    /// The first field out of its range (keys as above; the search's as "search.<key>"); none
    /// when all are in range.
    SettingCheck check() const;
    /// Throws ValueError ("contacts: <key>: <problem>") for check()'s issue.
    void validate() const;
};

/// Counts from one detection.
struct ContactDetectStats {
    std::size_t vertexContacts = 0, edgeContacts = 0, faceContacts = 0; ///< kept contacts
    std::size_t edgesSearched = 0, edgesCulled = 0; ///< edges whose closest point was searched / skipped
    std::size_t facesSearched = 0, facesCulled = 0;
    /// Of the culled edges and faces, those still inside the clear box an earlier detection
    /// found for them: culled with no query of the field.
    std::size_t elementsHeldClear = 0;
    /// Of the searched edges and faces, those whose last search still stands (warm starts:
    /// it found the element above the shell, and no corner has moved far enough since for
    /// phi to fall to it): no query of the field.
    std::size_t searchesReused = 0;
    /// Vertices held clear (culling): an earlier sample showed them far enough above the shell
    /// that they have not moved far enough since for phi to fall to it, so they were not
    /// sampled. Exact: they make no contact, and a search of an element at one of them samples
    /// it then.
    std::size_t verticesHeld = 0;
    /// Elements swept (continuous: fast and within reach of the shell over their motion), and
    /// the edge and face contacts found by a sweep rather than at the end positions (counted
    /// before maxContacts).
    std::size_t edgesSwept = 0, facesSwept = 0;
    std::size_t sweptContacts = 0;
    std::size_t contacts() const { return vertexContacts + edgeContacts + faceContacts; }
};

/// Contacts of one detection, structure of arrays, each of size(). Order: vertex contacts by
/// vertex index, then edge contacts by edge index (ClothModel::edges), then face contacts by
/// triangle index. Everything is in the Sdf's frame.
struct ContactBuffer {
    std::vector<ContactKind> kind;
    std::vector<std::array<std::uint32_t, 3>> vertices; ///< the element's vertices (unused: 0)
    std::vector<std::array<float, 3>> weights;          ///< barycentric weights (unused: 0)
    std::vector<Vec3f> point;   ///< contact point sum w_i x_i
    std::vector<Vec3f> normal;  ///< unit grad phi at the point
    std::vector<float> phi;     ///< phi at the point, m
    std::size_t overflow = 0;   ///< contacts found but dropped (maxContacts)
    ContactDetectStats stats;

    std::size_t size() const { return kind.size(); }
    /// Reserves room for `capacity` contacts, so that detections that find at most that many
    /// allocate nothing for the buffer (over a grid, a detection still makes one small
    /// SdfReader per block of elements it searches).
    void reserve(std::size_t capacity);
    int vertexCount(std::size_t c) const { return int(kind[c]) + 1; }
    void clear();
};

/// Finds contacts; owns the per-element scratch arrays, allocated once for a model (only those
/// the contact set needs: a vertex-only detector allocates nothing per edge or face).
class ContactDetector {
public:
    /// Throws ValueError for a negative thickness or margin, or bad search settings.
    ContactDetector(const ClothModel& model, const ContactDetectSettings& settings);

    /// Detects contacts of the cloth at positions x ((V, 3), in the Sdf's frame) into `out`.
    /// Elements whose vertices all have invMass 0 (pinned, kinematic) make no contacts.
    /// Parallel (TBB), and the same bits in `out` at any thread count.
    /// xStart ((V, 3), same frame, optional): the positions at the substep's start; with
    /// settings.continuous, fast edges and faces are swept from there to x. A swept contact
    /// stores point = the element point at x (the hit's weights), normal = the unit gradient
    /// where the sweep reached the shell, and phi = phi there plus the point's motion since
    /// along that normal (phi linearised from the hit, below the shell for a point that went
    /// on through), so the responses, which linearise phi along the normal from the stored
    /// point, push it back to the tangent plane the element must not cross.
    void detect(const ClothModel& model, const Sdf& sdf, const Vec3f* x, ContactBuffer& out,
                const Vec3f* xStart = nullptr);

    const ContactDetectSettings& settings() const { return mSettings; }

    /// Whether the last detect() culled element `element` (edges in model.edges order, then
    /// triangles), by a test or a hold, so that its closest point was not searched. False for
    /// an element it searched or skipped as immovable, and for every element of a set that
    /// detects only vertices. For audits: what culling spared, against the exact surface.
    bool culled(std::size_t element) const;
    /// Whether the last detect() took element `element`'s last search as it stood
    /// (ContactDetectStats::searchesReused) instead of running it again. For audits: such an
    /// element must have no point below the shell.
    bool reused(std::size_t element) const;

    /// The state one detection leaves for the next, as bytes for a checkpoint: per edge, then
    /// per face, the weights of its last search and whether that search stands
    /// (settings.warmStart), and the holds of culling (settings.culling: where the field was
    /// shown to stay above the shell around the element, which spares later detections its
    /// test); empty when it keeps neither. restoreState() takes them back (FormatError for
    /// bytes from another model or settings) for the next detection, whose Sdf must be the one
    /// they were found on. resetWarmStart() forgets the warm starts and the standing searches
    /// (the next searches start cold), not the holds.
    std::string saveState() const;
    void restoreState(const std::string& state);
    void resetWarmStart();
    /// The next detection's field is another than the last one's, even at the same address
    /// (a collider given a new grid): it forgets the holds and the standing searches, which
    /// only the field that showed them backs (the warm starts stay: they are only starts).
    void fieldChanged();

private:
    ContactDetectSettings mSettings;
    // Per element: found a contact? And its data, before compaction into the buffer.
    std::vector<float> mVertexPhi;
    std::vector<Vec3f> mVertexGrad;
    // Vertex holds (culling): where the vertex's last sample was taken and how far (squared;
    // < 0: no hold) it may move before it is sampled again; whether the last detection held it
    // (its mVertexPhi/mVertexGrad are then that older sample's). Not state: they change no
    // result, so checkpoints leave them out.
    // A vertex a search sampled again in the last detection is sampled with the others in the
    // next (set by the searches of any thread: relaxed atomics, no result depends on them).
    std::vector<Vec3f> mVertexRef;
    std::vector<float> mVertexAllowSq;
    std::vector<std::uint8_t> mVertexHeld;
    std::unique_ptr<std::atomic<std::uint8_t>[]> mVertexSearched;
    std::vector<Vec3f> mCenters;      // bounding-sphere centres: edges, then triangles
    std::vector<float> mRadii;
    std::vector<float> mCenterPhi;
    std::vector<ClosestPoint> mElementHit;
    // Warm starts: the weights the element's last search ended at, and whether it has one.
    std::vector<std::array<float, 3>> mWarmWeights;
    std::vector<std::uint8_t> mWarmValid;
    std::vector<std::uint8_t> mElementState; // see contact.cpp
    // Culling holds (see contact.cpp): per element, a box around its corners where the field
    // was shown to stay above the shell, and whether it holds one (or waits to try again); and
    // where its corners were when its own box or parts cleared it, with the squared distance
    // each may move from there staying clear (negative: none). A held element has no point
    // below the shell, so the contacts of a detection do not depend on them; later ones do
    // only through the warm starts of the searches they spare.
    std::vector<BBox3f> mClearBox;
    std::vector<std::uint8_t> mClearState;
    std::vector<std::array<Vec3f, 3>> mNearRef;
    std::vector<float> mNearSq;
    // Warm starts: where the corners were when the element's last search found it above the
    // shell, and the squared distance each may move from there before it is searched again
    // (negative: none).
    std::vector<std::array<Vec3f, 3>> mReuseRef;
    std::vector<float> mReuseSq;
    const Sdf* mStateSdf = nullptr;
    bool mStateAdopt = false; // restored holds and searches: the next Sdf is theirs
    std::vector<std::uint32_t> mCenterIndex; // culling: elements whose centre is sampled
    std::vector<Vec3f> mCenterPoint;
    std::vector<float> mCenterSampled;
    std::vector<std::uint8_t> mElementSwept; // continuous: 1 swept, 2 swept contact
    std::vector<std::uint8_t> mVertexFast;   // continuous: moved more than the thickness
    std::vector<std::uint32_t> mBlockOffset; // compaction: contacts before each block of items
    std::vector<ContactDetectStats> mBlockStats; // compaction: each block's counts
};

} // namespace sdfcloth
