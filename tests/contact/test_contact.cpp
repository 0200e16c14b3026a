// Contact detection: which elements touch, in what order, culling, overflow, determinism.
#include <sdfcloth/bake/bake.h>
#include <sdfcloth/cloth/model.h>
#include <sdfcloth/contact/contact.h>
#include <sdfcloth/io/vdb_io.h>
#include <sdfcloth/sdf/analytic.h>
#include <sdfcloth/sdf/vdb_sdf.h>
#include <sdfcloth/util/errors.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

using namespace sdfcloth;

namespace {

/// A coarse n x n cloth of side `size` at height y over the XZ plane.
ClothModel coarseCloth(int n, float size, float y)
{
    RectangleSettings r;
    r.columns = r.rows = n;
    r.width = r.height = size;
    r.center = {0.f, y, 0.f};
    return makeRectangleModel(r, 0.1f);
}

ContactBuffer detect(const ClothModel& m, const Sdf& sdf, ContactDetectSettings s)
{
    ContactDetector d(m, s);
    ContactBuffer b;
    d.detect(m, sdf, m.rest.positions.data(), b);
    return b;
}

bool sameBits(const ContactBuffer& a, const ContactBuffer& b)
{
    if (a.size() != b.size() || a.overflow != b.overflow) return false;
    const auto eq = [](const auto& x, const auto& y) {
        // (memcmp must not see the null data() of an empty vector, even for 0 bytes.)
        return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
    };
    return eq(a.kind, b.kind) && eq(a.vertices, b.vertices) && eq(a.weights, b.weights) && eq(a.point, b.point) &&
           eq(a.normal, b.normal) && eq(a.phi, b.phi);
}

} // namespace

TEST(ContactDetector, AFacePokedBetweenItsVerticesIsFoundOnlyWithFaceContacts)
{
    // 3 x 3 vertices, 1 m cells; a sphere of radius 0.3 pokes 0.05 m through the middle of the
    // first quad, far from every vertex and edge.
    const ClothModel m = coarseCloth(3, 2.f, 0.f);
    const Tri& t = m.rest.triangles[0];
    const Vec3f c = (m.rest.positions[t[0]] + m.rest.positions[t[1]] + m.rest.positions[t[2]]) * (1.f / 3.f);
    const SphereSdf sphere(c - Vec3f{0.f, 0.25f, 0.f}, 0.3f);
    ContactDetectSettings s;
    s.thickness = 0.01f;
    s.set = ContactSet::Vertex;
    EXPECT_EQ(detect(m, sphere, s).size(), 0u);
    s.set = ContactSet::VertexEdge;
    EXPECT_EQ(detect(m, sphere, s).size(), 0u);
    s.set = ContactSet::VertexEdgeFace;
    const ContactBuffer b = detect(m, sphere, s);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b.kind[0], ContactKind::Face);
    EXPECT_EQ(b.vertices[0], (std::array<std::uint32_t, 3>{t[0], t[1], t[2]}));
    EXPECT_NEAR(b.phi[0], -0.05f, 1e-3f);
    EXPECT_NEAR(b.normal[0].y, 1.f, 1e-3f);
    EXPECT_NEAR(length(b.point[0] - c), 0.f, 2e-3f);
    EXPECT_EQ(b.stats.faceContacts, 1u);
    EXPECT_GT(b.stats.facesCulled, 0u); // the other triangles are far from the sphere
    EXPECT_EQ(b.stats.facesCulled + b.stats.facesSearched, m.rest.triangles.size());
}

TEST(ContactDetector, OrderIsVerticesThenEdgesThenFacesAndCornersAreNotCountedTwice)
{
    // A cloth lying on a plane: every vertex is a contact. Edges and faces have their minimum
    // everywhere (a flat plane): they report interior points only, never at a corner.
    const ClothModel m = coarseCloth(5, 1.f, 0.002f);
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.f);
    ContactDetectSettings s;
    s.thickness = 0.005f;
    const ContactBuffer b = detect(m, plane, s);
    ASSERT_GE(b.size(), m.vertexCount());
    for (std::size_t c = 0; c + 1 < b.size(); ++c) {
        ASSERT_LE(int(b.kind[c]), int(b.kind[c + 1]));
        if (b.kind[c] == b.kind[c + 1] && b.kind[c] == ContactKind::Vertex) ASSERT_LT(b.vertices[c][0], b.vertices[c + 1][0]);
    }
    EXPECT_EQ(b.stats.vertexContacts, m.vertexCount());
    for (std::size_t c = 0; c < b.size(); ++c) {
        for (int k = 0; k < b.vertexCount(c); ++k) EXPECT_GT(b.weights[c][k], s.interiorWeight);
        EXPECT_NEAR(b.phi[c], 0.002f, 1e-6f);
    }
}

TEST(ContactDetector, CullingChangesNothingButTheWork)
{
    // Over a bumpy solid (a torus and a box corner), culling must keep every contact.
    const ClothModel m = coarseCloth(21, 2.f, 0.05f);
    const TorusSdf torus({0.f, 0.f, 0.f}, 0.5f, 0.06f);
    const BoxSdf box({0.6f, -0.2f, 0.6f}, {0.3f, 0.26f, 0.3f});
    for (const Sdf* sdf : {static_cast<const Sdf*>(&torus), static_cast<const Sdf*>(&box)}) {
        ContactDetectSettings s;
        s.thickness = 0.02f;
        s.culling = false;
        const ContactBuffer all = detect(m, *sdf, s);
        s.culling = true;
        const ContactBuffer culled = detect(m, *sdf, s);
        EXPECT_GT(all.size(), 0u) << sdf->describe();
        EXPECT_TRUE(sameBits(all, culled)) << sdf->describe();
        EXPECT_GT(culled.stats.facesCulled + culled.stats.edgesCulled, 0u);
        EXPECT_EQ(all.stats.facesCulled + all.stats.edgesCulled, 0u);
    }
}

namespace {

/// The culling tests' solid: a torus about y (R 0.4 m, r 0.1 m).
TorusSdf cullingTorus() { return TorusSdf({0.f, 0.f, 0.f}, 0.4f, 0.1f); }

/// `sdf` sampled into a 2-voxel band of 4 mm voxels (saturated 8 mm out).
openvdb::FloatGrid::Ptr narrowBand(const Sdf& sdf)
{
    initializeOpenVdb();
    const float voxel = 0.004f;
    return sampleSdfLevelSet(sdf, sdf.wsBounds(), voxel, 2 * voxel, 2 * voxel);
}

/// A 41 x 41, 1.2 m cloth at height y, each vertex moved by up to 6 cm along each axis (drawn
/// from rng in vertex order, x then y then z).
ClothModel crumpledCloth(float y, std::mt19937& rng)
{
    ClothModel m = coarseCloth(41, 1.2f, y);
    std::uniform_real_distribution<float> u(-0.06f, 0.06f);
    for (Vec3f& p : m.rest.positions) p += Vec3f{u(rng), u(rng), u(rng)};
    return m;
}

} // namespace

TEST(ContactDetector, CullingOnANarrowBandGridSeesPastTheBand)
{
    // A crumpled cloth (vertices jittered by up to 6 cm) around a torus sampled into a 2-voxel
    // band (saturated 8 mm out): elements are 2-5 cm across, so phi at a centre can never clear
    // a bounding sphere; the grid's value floor must. Same bits as unculled detection, and at
    // least 90% of the elements farther than their radius plus the thickness from the exact
    // torus' count culled.
    const TorusSdf torus = cullingTorus();
    const VdbSdf grid(narrowBand(torus));
    std::mt19937 rng(7);
    const ClothModel m = crumpledCloth(0.08f, rng);
    ContactDetectSettings s;
    s.thickness = 0.005f;
    s.warmStart = false;
    s.culling = false;
    const ContactBuffer all = detect(m, grid, s);
    s.culling = true;
    const ContactBuffer culled = detect(m, grid, s);
    EXPECT_GT(all.stats.faceContacts + all.stats.edgeContacts, 0u);
    EXPECT_TRUE(sameBits(all, culled));
    // Elements whose centre is farther from the exact torus than their radius plus the
    // thickness: the detector reports counts, not which elements it culled, so the totals.
    std::size_t far = 0;
    for (const Edge& e : m.edges) {
        const BoundingSphere b = boundingSphere(m.rest.positions[e[0]], m.rest.positions[e[1]]);
        far += torus.wsValue(b.center) > b.radius + s.thickness;
    }
    for (const Tri& t : m.rest.triangles) {
        const BoundingSphere b = boundingSphere(m.rest.positions[t[0]], m.rest.positions[t[1]], m.rest.positions[t[2]]);
        far += torus.wsValue(b.center) > b.radius + s.thickness;
    }
    const std::size_t nCulled = culled.stats.edgesCulled + culled.stats.facesCulled;
    std::printf("[ stats    ] narrow-band torus: %zu of %zu elements farther than radius + thickness, %zu culled\n", far,
                m.edges.size() + m.rest.triangles.size(), nCulled);
    EXPECT_GE(double(nCulled), 0.9 * double(far));
}

TEST(ContactDetector, CulledElementsReuseTheirClearBoxesAndNoContactIsMissed)
{
    // The crumpled cloth of the last test drifts onto the narrow-band torus over 40 detections
    // (0.5 mm a detection, with 0.2 mm of noise, and one 3 cm jump): a detector that culls,
    // carried over all of them, gives the same bits as an unculled one every time, and most of
    // what it culls it culls from the clear boxes earlier detections found, asking nothing.
    const TorusSdf torus = cullingTorus();
    const VdbSdf grid(narrowBand(torus));
    std::mt19937 rng(11);
    const ClothModel m = crumpledCloth(0.14f, rng);
    std::uniform_real_distribution<float> noise(-0.0002f, 0.0002f);
    ContactDetectSettings s;
    s.set = ContactSet::VertexEdgeFace;
    s.thickness = 0.005f;
    s.warmStart = false; // a culled element keeps its last search's point: the unculled would move on
    ContactDetector culled(m, s);
    s.culling = false;
    ContactDetector all(m, s);
    std::vector<Vec3f> x = m.rest.positions;
    ContactBuffer a, b;
    std::size_t culledLater = 0, heldLater = 0, heldAtJump = 0, contacts = 0, verticesHeldLater = 0;
    for (int k = 0; k < 40; ++k) {
        for (Vec3f& p : x) p += Vec3f{noise(rng), -0.0005f + noise(rng), noise(rng)};
        if (k == 20)
            for (Vec3f& p : x) p.x += 0.03f;
        all.detect(m, grid, x.data(), b);
        culled.detect(m, grid, x.data(), a);
        ASSERT_TRUE(sameBits(a, b)) << "detection " << k;
        ASSERT_LE(a.stats.elementsHeldClear, a.stats.edgesCulled + a.stats.facesCulled);
        contacts += a.stats.edgeContacts + a.stats.faceContacts;
        if (k == 0) EXPECT_EQ(a.stats.elementsHeldClear, 0u);
        if (k == 20) heldAtJump = a.stats.elementsHeldClear;
        if (k >= 5 && k != 20) {
            culledLater += a.stats.edgesCulled + a.stats.facesCulled;
            heldLater += a.stats.elementsHeldClear;
            verticesHeldLater += a.stats.verticesHeld;
        }
    }
    EXPECT_GT(contacts, 0u);
    EXPECT_EQ(heldAtJump, 0u) << "a 3 cm jump leaves every clear box";
    std::printf("[ stats    ] drifting cloth: %zu elements culled, %zu of them held clear; %zu vertex samples held\n",
                culledLater, heldLater, verticesHeldLater);
    EXPECT_GT(double(heldLater), 0.5 * double(culledLater));
    // Most vertices are far above the torus, drifting 0.5 mm a detection: held, not sampled.
    EXPECT_GT(double(verticesHeldLater), 0.5 * 34.0 * double(m.vertexCount()));
}

TEST(ContactDetector, AVertexHeldClearIsSampledAgainPastItsAllowanceAndMissesNoContact)
{
    // One quad 8 mm over a plane, shell 5 mm, vertex contacts: a vertex sampled there is
    // held, not sampled again, while it stays within 0.99 x 3 mm of where it was (gradient
    // bound 1). Moved 0.98 of that, all 4 stay held and make no contact; 1.01 of it, all 4
    // are sampled again; moved into the shell, the contacts are a fresh detector's, bit for
    // bit. (With element contacts, the corners of a searched element are sampled each time:
    // the drifting-cloth test above holds vertices there.)
    const float h = 0.008f, thickness = 0.005f;
    const ClothModel m = coarseCloth(2, 0.2f, h);
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.f);
    ContactDetectSettings s;
    s.thickness = thickness;
    s.set = ContactSet::Vertex;
    {
        ContactDetector d(m, s);
        const float allow = 0.99f * (h - thickness);
        std::vector<Vec3f> x = m.rest.positions;
        ContactBuffer b;
        d.detect(m, plane, x.data(), b);
        EXPECT_EQ(b.stats.verticesHeld, 0u);
        for (Vec3f& p : x) p.y = h - 0.98f * allow;
        d.detect(m, plane, x.data(), b);
        EXPECT_EQ(b.stats.verticesHeld, 4u);
        EXPECT_EQ(b.size(), 0u);
        for (Vec3f& p : x) p.y = h - 1.01f * allow;
        d.detect(m, plane, x.data(), b);
        EXPECT_EQ(b.stats.verticesHeld, 0u);
        for (Vec3f& p : x) p.y = 0.5f * thickness;
        d.detect(m, plane, x.data(), b);
        ContactDetector fresh(m, s);
        ContactBuffer f;
        fresh.detect(m, plane, x.data(), f);
        EXPECT_EQ(f.stats.vertexContacts, 4u);
        EXPECT_TRUE(sameBits(b, f));
        // A vertex sampled at infinity (a blown-up step) holds nothing: back in the shell, its
        // contact is found again.
        std::vector<Vec3f> far = x;
        far[0].y = INFINITY;
        d.detect(m, plane, far.data(), b);
        d.detect(m, plane, x.data(), b);
        EXPECT_EQ(b.stats.verticesHeld, 0u);
        EXPECT_TRUE(sameBits(b, f));
        // Without culling, no vertex is held.
        s.culling = false;
        ContactDetector off(m, s);
        for (int k = 0; k < 2; ++k) off.detect(m, plane, m.rest.positions.data(), b);
        EXPECT_EQ(b.stats.verticesHeld, 0u);
    }
}

TEST(ContactDetector, HeldVerticesGiveTheBitsOfSampledOnesOnAGrid)
{
    // Vertex contacts only (culling then holds nothing but vertices): the crumpled cloth
    // drifting down onto the narrow-band torus and swinging sideways, 60 detections. A
    // detector that holds vertices gives the bits of one that samples every vertex each time.
    const TorusSdf torus = cullingTorus();
    const VdbSdf grid(narrowBand(torus));
    std::mt19937 rng(5);
    const ClothModel m = crumpledCloth(0.14f, rng);
    std::uniform_real_distribution<float> noise(-0.0003f, 0.0003f);
    ContactDetectSettings s;
    s.set = ContactSet::Vertex;
    s.thickness = 0.005f;
    ContactDetector held(m, s);
    s.culling = false;
    ContactDetector all(m, s);
    std::vector<Vec3f> x = m.rest.positions;
    ContactBuffer a, b;
    std::size_t heldTotal = 0, contacts = 0;
    for (int k = 0; k < 60; ++k) {
        const float swing = 0.002f * std::sin(0.2f * float(k));
        for (Vec3f& p : x) p += Vec3f{swing + noise(rng), -0.001f + noise(rng), noise(rng)};
        held.detect(m, grid, x.data(), a);
        all.detect(m, grid, x.data(), b);
        ASSERT_TRUE(sameBits(a, b)) << "detection " << k;
        heldTotal += a.stats.verticesHeld;
        contacts += a.stats.vertexContacts;
    }
    std::printf("[ stats    ] drifting cloth, vertices: %zu of %zu samples held, %zu contacts\n", heldTotal,
                60 * m.vertexCount(), contacts);
    EXPECT_GT(contacts, 0u);
    EXPECT_GT(heldTotal, 0u);
}

TEST(ContactDetector, AnElementClearedNearTheShellIsHeldWhileItsCornersStayClose)
{
    // A cloth hovering 2.5 mm above the 5 mm shell of a narrow-band box's top face, where every
    // grown clear box reaches the shell but the element's own parts clear it with a floor above
    // the shell, jitters by up to 0.02 mm a detection: after the first detection its elements
    // are held with no test, as long as no corner strays farther than that floor allows; the
    // contacts have the bits of unculled detection throughout. Dropped 3 mm onto the shell,
    // every hold ends.
    const BoxSdf box({0.f, 0.f, 0.f}, {0.3f, 0.1f, 0.3f});
    const VdbSdf grid(narrowBand(box));
    const float thickness = 0.005f;
    const ClothModel m = coarseCloth(21, 0.4f, 0.1f + thickness + 0.0025f);
    ContactDetectSettings s;
    s.set = ContactSet::VertexEdgeFace;
    s.thickness = thickness;
    s.warmStart = false;
    const ContactDetectSettings culling = s;
    ContactDetector culled(m, s);
    s.culling = false;
    ContactDetector all(m, s);
    const std::size_t elements = m.edges.size() + m.rest.triangles.size();
    std::string saved; // the holds, as a checkpoint keeps them
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> jitter(-0.00002f, 0.00002f);
    std::vector<Vec3f> x = m.rest.positions;
    ContactBuffer a, b;
    for (int k = 0; k < 30; ++k) {
        for (Vec3f& p : x) {
            const float dx = jitter(rng), dy = jitter(rng), dz = jitter(rng);
            p += Vec3f{dx, dy, dz};
        }
        all.detect(m, grid, x.data(), b);
        culled.detect(m, grid, x.data(), a);
        ASSERT_TRUE(sameBits(a, b)) << "detection " << k;
        ASSERT_EQ(a.stats.edgesCulled + a.stats.facesCulled, elements) << "detection " << k;
        if (k == 0) EXPECT_EQ(a.stats.elementsHeldClear, 0u);
        else EXPECT_EQ(a.stats.elementsHeldClear, elements) << "detection " << k;
        if (k == 10) saved = culled.saveState();
        if (k == 11) {
            // A detector restored from the state saved after the last detection holds the same.
            ContactDetector resumed(m, culling);
            resumed.restoreState(saved);
            ContactBuffer r;
            resumed.detect(m, grid, x.data(), r);
            EXPECT_TRUE(sameBits(r, a));
            EXPECT_EQ(r.stats.elementsHeldClear, elements);
        }
    }
    for (Vec3f& p : x) p.y -= 0.003f;
    all.detect(m, grid, x.data(), b);
    culled.detect(m, grid, x.data(), a);
    EXPECT_TRUE(sameBits(a, b));
    EXPECT_GT(a.stats.vertexContacts, 0u);
    EXPECT_EQ(a.stats.elementsHeldClear, 0u) << "3 mm is past every corner's allowance";
}

TEST(ContactDetector, AnElementWhoseBoxReachesTheSolidIsCulledByItsParts)
{
    // One face, 20 voxels across, slanted at 45 degrees on the plane x + y = offset over a
    // sphere (r 0.3) sampled into a 3-voxel band: at offset 0.55 it is 8.9 cm from the surface,
    // but its box holds a stretch of it; the boxes of its parts do not. Culled, with the same
    // bits as unculled detection; and at 0.42 (3 mm inside the sphere) it is not.
    initializeOpenVdb();
    const SphereSdf sphere({0.f, 0.f, 0.f}, 0.3f);
    const float voxel = 0.01f;
    const VdbSdf grid(sampleSdfLevelSet(sphere, sphere.wsBounds(), voxel, 3 * voxel, 3 * voxel));
    for (const float offset : {0.55f, 0.42f}) {
        TriMesh mesh;
        const float c = 0.5f * offset; // the face's centre (c, c, 0) is the plane's closest point
        mesh.positions = {{c + 0.1f, c - 0.1f, -0.05f}, {c - 0.1f, c + 0.1f, -0.05f}, {c, c, 0.1f}};
        mesh.triangles = {{0, 1, 2}};
        const ClothModel m = makeClothModel(mesh, 0.1f);
        ContactDetectSettings s;
        s.set = ContactSet::VertexEdgeFace;
        s.thickness = 0.005f;
        s.warmStart = false;
        BBox3f box;
        for (const Vec3f& p : mesh.positions) box.expand(p);
        ASSERT_FALSE(grid.wsBoxAbove(box, s.thickness)) << "the face's box must reach the shell";
        const ContactBuffer culled = detect(m, grid, s);
        s.culling = false;
        const ContactBuffer all = detect(m, grid, s);
        EXPECT_TRUE(sameBits(culled, all)) << offset;
        if (offset > 0.45f) {
            EXPECT_EQ(culled.stats.facesCulled, 1u);
            EXPECT_EQ(all.size(), 0u);
        } else {
            EXPECT_EQ(culled.stats.facesCulled, 0u);
            EXPECT_GT(all.stats.faceContacts, 0u);
        }
    }
}

TEST(ContactDetector, OverflowKeepsTheFirstContactsAndCountsTheRest)
{
    const ClothModel m = coarseCloth(5, 1.f, 0.f);
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.f);
    ContactDetectSettings s;
    s.set = ContactSet::Vertex;
    s.maxContacts = 7;
    const ContactBuffer b = detect(m, plane, s);
    ASSERT_EQ(b.size(), 7u);
    EXPECT_EQ(b.overflow, m.vertexCount() - 7);
    for (std::uint32_t c = 0; c < 7; ++c) EXPECT_EQ(b.vertices[c][0], c);
}

TEST(ContactDetector, ElementsThatCannotMoveMakeNoContacts)
{
    ClothModel m = coarseCloth(3, 1.f, 0.f);
    std::fill(m.invMass.begin(), m.invMass.end(), 0.f);
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.1f);
    EXPECT_EQ(detect(m, plane, ContactDetectSettings{}).size(), 0u);
}

TEST(ContactDetector, SameBitsAtOneAndFourThreads)
{
    const ClothModel m = coarseCloth(41, 2.f, 0.1f);
    const SphereSdf sphere({0.1f, -0.35f, 0.05f}, 0.5f);
    ContactDetectSettings s;
    s.thickness = 0.01f;
    // Three detections by one detector as the cloth sinks: the later ones warm-start from the
    // earlier ones' points, which must not depend on the thread count either.
    const auto run = [&](int threads) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
        ContactDetector d(m, s);
        ContactBuffer b;
        std::vector<Vec3f> x = m.rest.positions;
        for (int k = 0; k < 3; ++k) {
            for (Vec3f& p : x) p.y -= 0.004f;
            d.detect(m, sphere, x.data(), b);
        }
        return b;
    };
    const ContactBuffer one = run(1), four = run(4);
    EXPECT_GT(one.size(), 0u);
    EXPECT_TRUE(sameBits(one, four));
}

TEST(ContactDetector, WarmStartsFollowATipBetweenTheVertices)
{
    // A cone's tip pokes 1 cm up through the first triangle of a coarse cloth, off its centroid.
    // With one search iteration per detection a cold detector never finds it (its corners and
    // centroid are far from the tip); a warm one goes on from where it stopped and holds it
    // after a few detections, as it would over a contact's first substeps.
    const ClothModel m = coarseCloth(3, 0.4f, 0.f);
    const Tri& t = m.rest.triangles[0];
    const Vec3f* x = m.rest.positions.data();
    const Vec3f tip = x[t[0]] * 0.6f + x[t[1]] * 0.3f + x[t[2]] * 0.1f;
    const ConeSdf cone(tip - Vec3f{0.f, 0.3f, 0.f}, tip + Vec3f{0.f, 0.01f, 0.f}, 0.1f);
    ContactDetectSettings s;
    s.thickness = 0.005f;
    s.search.iterations = 1;
    s.warmStart = false;
    ContactDetector cold(m, s);
    s.warmStart = true;
    ContactDetector warm(m, s);
    {
        ContactDetectSettings none = s;
        none.warmStart = false;
        none.culling = false;
        EXPECT_TRUE(ContactDetector(m, none).saveState().empty()); // no warm starts, no culling: nothing kept
    }
    ContactBuffer bc, bw, first;
    cold.detect(m, cone, x, bc);
    warm.detect(m, cone, x, first);
    EXPECT_TRUE(sameBits(bc, first)) << "the first detection has nothing to warm-start from";
    EXPECT_EQ(bc.stats.faceContacts, 0u);
    std::string saved;
    ContactBuffer afterSave; // what the original detected right after its state was saved
    for (int k = 0; k < 20; ++k) {
        if (k == 3) saved = warm.saveState();
        cold.detect(m, cone, x, bc);
        warm.detect(m, cone, x, bw);
        if (k == 3) afterSave = bw;
    }
    EXPECT_EQ(bc.stats.faceContacts, 0u) << "cold searches do not learn";
    ASSERT_EQ(bw.stats.faceContacts, 1u);
    const std::size_t f = bw.size() - 1;
    EXPECT_EQ(bw.kind[f], ContactKind::Face);
    EXPECT_NEAR(bw.phi[f], cone.wsValue(tip), 1e-4f);
    EXPECT_NEAR(length(bw.point[f] - tip), 0.f, 2e-3f);

    // Checkpoints: a detector given the saved state detects what the original did next.
    ContactDetector a(m, s), b(m, s);
    a.restoreState(saved);
    b.restoreState(saved);
    ContactBuffer ba, bb;
    a.detect(m, cone, x, ba);
    b.detect(m, cone, x, bb);
    EXPECT_TRUE(sameBits(ba, afterSave));
    EXPECT_FALSE(sameBits(afterSave, first)) << "by then the warm state must matter (a cold detector finds `first`)";
    EXPECT_TRUE(sameBits(ba, bb));
    EXPECT_EQ(a.saveState(), b.saveState());
    // Forgotten, the next detection is a cold one again.
    warm.resetWarmStart();
    warm.detect(m, cone, x, bw);
    EXPECT_TRUE(sameBits(bw, first));
    // State for another model, or for a detector that keeps none, is refused.
    ContactDetector other(coarseCloth(4, 0.4f, 0.f), s);
    EXPECT_THROW(other.restoreState(saved), FormatError);
    EXPECT_THROW(other.restoreState(saved.substr(0, 5)), FormatError);
    EXPECT_THROW(cold.restoreState(saved), FormatError);
    ContactDetectSettings none = s;
    none.warmStart = false;
    none.culling = false;
    ContactDetector keepsNothing(m, none);
    EXPECT_NO_THROW(keepsNothing.restoreState(""));
    EXPECT_THROW(keepsNothing.restoreState(saved), FormatError);
}

TEST(ContactDetector, RejectsBadSettings)
{
    const ClothModel m = coarseCloth(3, 1.f, 0.f);
    ContactDetectSettings s;
    s.thickness = -1.f;
    EXPECT_THROW(ContactDetector(m, s), ValueError);
    s = {};
    s.margin = NAN;
    EXPECT_THROW(ContactDetector(m, s), ValueError);
    s = {};
    s.search.iterations = -1;
    EXPECT_THROW(ContactDetector(m, s), ValueError);
}

TEST(ContactDetectSettings, CheckNamesTheFieldOutOfRangeAsSceneFilesDo)
{
    EXPECT_FALSE(ContactDetectSettings{}.check().has_value());
    const auto issue = [](auto&& set) {
        ContactDetectSettings s;
        set(s);
        const SettingCheck c = s.check();
        return c ? c->key + ": " + c->problem : std::string("none");
    };
    EXPECT_EQ(issue([](auto& s) { s.thickness = -0.01f; }), "thickness: must be >= 0, got -0.01");
    EXPECT_EQ(issue([](auto& s) { s.thickness = 0.f; }), "none"); // contact at the surface itself
    EXPECT_EQ(issue([](auto& s) { s.margin = INFINITY; }), "margin: must be >= 0, got inf");
    EXPECT_EQ(issue([](auto& s) { s.elementSlack = 1.f; }), "element_slack: must be in [0, 1), got 1");
    EXPECT_EQ(issue([](auto& s) { s.interiorWeight = 0.5f; }), "interior_weight: must be in [0, 1/3), got 0.5");
    EXPECT_EQ(issue([](auto& s) { s.search.iterations = -2; }), "search.iterations: must be >= 0, got -2");
    EXPECT_EQ(issue([](auto& s) { s.search.stepSize = 0.f; }), "search.step_size: must be > 0, got 0");
    EXPECT_EQ(issue([](auto& s) { s.search.tolerance = NAN; }), "search.tolerance: must be >= 0, got nan");
    // The first in field order.
    EXPECT_EQ(issue([](auto& s) { s.margin = -1.f, s.search.stepSize = -1.f; }), "margin: must be >= 0, got -1");
    ContactDetectSettings bad;
    bad.elementSlack = -0.5f;
    try {
        bad.validate();
        ADD_FAILURE() << "no throw";
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "contacts: element_slack: must be in [0, 1), got -0.5");
    }
}

/// The grid through its own queries only: no reader (the detector then queries it one call at
/// a time, as before readers).
class PerQuerySdf final : public Sdf {
public:
    explicit PerQuerySdf(const Sdf& inner) : mInner(inner) {}
    float wsValue(const Vec3f& p) const override { return mInner.wsValue(p); }
    float wsValueAndGradient(const Vec3f& p, Vec3f* g) const override { return mInner.wsValueAndGradient(p, g); }
    void wsSample(const Vec3f* p, std::size_t n, float* phi, Vec3f* g) const override { mInner.wsSample(p, n, phi, g); }
    float gradientBound() const override { return mInner.gradientBound(); }
    float wsBoxFloor(const BBox3f& box, float level) const override { return mInner.wsBoxFloor(box, level); }
    float valueCeiling() const override { return mInner.valueCeiling(); }
    BBox3f wsBounds() const override { return mInner.wsBounds(); }
    std::string describe() const override { return mInner.describe(); }

private:
    const Sdf& mInner;
};

TEST(ContactDetector, AGridReadThroughReadersGivesThePerQueryBits)
{
    // The detector reads a grid through one SdfReader per block of elements: the contacts,
    // warm starts and sweeps must be those of reading it one query at a time. A cloth falls fast
    // (sweeps) onto a sphere grid and on into it, deeper than the band (the far field, built
    // lazily by the first deep read of each), over three detections (warm starts carried).
    initializeOpenVdb();
    const SphereSdf sphere({0.02f, -0.3f, 0.01f}, 0.3f);
    const auto grid = sampleSdfLevelSet(sphere, sphere.wsBounds(), 0.01, 0.03, 0.03);
    for (const auto interp : {SdfInterpolation::Trilinear, SdfInterpolation::TriquadraticBSpline}) {
        const VdbSdf withReader(grid, {interp}), plain(grid, {interp});
        ASSERT_NE(withReader.reader(), nullptr);
        const PerQuerySdf perQuery(plain);
        ASSERT_EQ(perQuery.reader(), nullptr);
        const ClothModel m = coarseCloth(21, 0.8f, 0.02f);
        ContactDetectSettings s;
        s.set = ContactSet::VertexEdgeFace;
        s.thickness = 0.01f;
        s.continuous = true;
        ContactDetector a(m, s), b(m, s);
        ContactBuffer ba, bb;
        std::vector<Vec3f> x = m.rest.positions, xStart = x;
        for (int k = 0; k < 3; ++k) {
            xStart = x;
            for (Vec3f& p : x) p.y -= 0.05f;
            a.detect(m, withReader, x.data(), ba, xStart.data());
            b.detect(m, perQuery, x.data(), bb, xStart.data());
            ASSERT_TRUE(sameBits(ba, bb)) << "detection " << k;
            EXPECT_EQ(ba.stats.edgesSwept + ba.stats.facesSwept, bb.stats.edgesSwept + bb.stats.facesSwept);
            EXPECT_EQ(a.saveState(), b.saveState());
        }
        EXPECT_GT(ba.stats.edgeContacts + ba.stats.faceContacts, 0u);
        EXPECT_GT(ba.stats.edgesSwept + ba.stats.facesSwept, 0u) << "no element was swept";
        EXPECT_TRUE(withReader.farFieldBuilt() && plain.farFieldBuilt()) << "no read went deeper than the band";
    }
}

TEST(ContactDetector, AStandingSearchIsNotRunAgainAndMissesNoContact)
{
    // A cloth settling onto the narrow-band torus: wrapped over its top ring, its vertices
    // 0.2 mm above the shell where they reach it (3 cm cells: the tube reaches between the
    // vertices of some elements and not of others), sinking 0.01 mm a detection with 0.005 mm
    // of noise (10 mm/s at a 1 ms substep), its vertices held on the shell. A warm detector takes the searches
    // that found their element above the shell as they stood while the corners stay close;
    // every element it so spares has no point below the shell (a 16-per-side lattice of the
    // grid's own phi), and it finds the edge and face contacts a warm detector that searches
    // every element again finds.
    const TorusSdf torus = cullingTorus();
    const VdbSdf grid(narrowBand(torus));
    const float thickness = 0.005f;
    // Vertices 6 mm below the shell's top, then raised onto it: the cloth wraps the tube there.
    const ClothModel m = coarseCloth(41, 1.2f, 0.1f + thickness - 0.006f);
    const auto holdOnShell = [&](Vec3f& p, float level) {
        for (int i = 0; i < 4; ++i) {
            Vec3f g;
            const float f = grid.wsValueAndGradient(p, &g);
            if (f < level && lengthSq(g) > 0.f) p += g * ((level - f) / length(g));
        }
    };
    ContactDetectSettings s;
    s.set = ContactSet::VertexEdgeFace;
    s.thickness = thickness;
    ContactDetector warm(m, s);
    s.reuseSearches = false;
    ContactDetector again(m, s);
    const float elementLimit = thickness * (1.f - s.elementSlack);
    const std::size_t ne = m.edges.size(), nel = ne + m.rest.triangles.size();
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> noise(-0.000005f, 0.000005f);
    std::vector<Vec3f> x = m.rest.positions;
    for (Vec3f& p : x) holdOnShell(p, thickness + 0.0002f);
    ContactBuffer a, b;
    std::size_t searchedLater = 0, reusedLater = 0, elementContacts = 0;
    // The searches' own accuracy: they stop where a step moves no weight by 1e-4.
    const float tolerance = 0.01f * thickness;
    float worst = -1.f; // deepest interior point of a reused element below the shell
    std::size_t marginal = 0; // contacts found by one detector only
    for (int k = 0; k < 40; ++k) {
        for (Vec3f& p : x) {
            p += Vec3f{noise(rng), -0.00001f + noise(rng), noise(rng)};
            holdOnShell(p, thickness); // as the vertex contacts hold it
        }
        warm.detect(m, grid, x.data(), a);
        again.detect(m, grid, x.data(), b);
        // The same edge and face contacts, but for those within the searches' accuracy of the
        // shell: two warm histories may end a search on either side of it.
        for (const auto* pair : {&a, &b}) {
            const ContactBuffer& one = *pair;
            const ContactBuffer& other = pair == &a ? b : a;
            for (std::size_t i = 0; i < one.size(); ++i) {
                if (one.kind[i] == ContactKind::Vertex) continue;
                bool both = false;
                for (std::size_t j = 0; j < other.size() && !both; ++j) both = other.vertices[j] == one.vertices[i];
                ASSERT_TRUE(both || one.phi[i] > elementLimit - tolerance)
                    << "detection " << k << ": a contact " << (pair == &a ? "reusing" : "searching again")
                    << " only, phi " << one.phi[i];
                marginal += !both;
            }
        }
        elementContacts += a.stats.edgeContacts + a.stats.faceContacts;
        std::size_t reused = 0;
        for (std::size_t e = 0; e < nel; ++e) {
            if (!warm.reused(e)) continue;
            ++reused;
            const std::uint32_t* v = e < ne ? m.edges[e].data() : m.rest.triangles[e - ne].data();
            const int count = e < ne ? 2 : 3;
            // A contact belongs where a point strictly inside the element lies below the shell
            // and below the corners' phi interpolated linearly (ContactDetectSettings).
            constexpr int n = 16;
            float corner[3] = {};
            for (int c = 0; c < count; ++c) corner[c] = grid.wsValue(x[v[c]]);
            for (int i = 1; i < n; ++i)
                for (int j = count == 3 ? 1 : 0; j <= (count == 3 ? n - 1 - i : 0); ++j) {
                    const float w[3] = {1.f - float(i + j) / n, float(i) / n, float(j) / n};
                    Vec3f p = x[v[0]] * w[0] + x[v[1]] * w[1];
                    if (count == 3) p += x[v[2]] * w[2];
                    const float f = grid.wsValue(p);
                    const float linear = w[0] * corner[0] + w[1] * corner[1] + w[2] * corner[2];
                    if (f < linear) worst = std::max(worst, elementLimit - f);
                    ASSERT_FALSE(f < elementLimit - tolerance && f < linear)
                        << "detection " << k << ", element " << e << ": phi " << f << " at weights " << w[0] << ", "
                        << w[1] << ", " << w[2];
                }
        }
        EXPECT_EQ(reused, a.stats.searchesReused);
        if (k == 0) EXPECT_EQ(reused, 0u);
        if (k >= 5) {
            searchedLater += a.stats.edgesSearched + a.stats.facesSearched;
            reusedLater += reused;
        }
    }
    EXPECT_GT(elementContacts, 0u);
    std::printf("[ stats    ] settling cloth: %zu searches, %zu of them standing; deepest point of one below the shell: "
                "%.3g mm; %zu of %zu element contacts found by one detector only\n",
                searchedLater, reusedLater, double(worst) * 1e3, marginal, elementContacts);
    // About half: the others found contacts, or their lowest point on a side, below the shell.
    EXPECT_GT(double(reusedLater), 0.4 * double(searchedLater));
    // Forgotten, no search stands.
    warm.resetWarmStart();
    warm.detect(m, grid, x.data(), a);
    EXPECT_EQ(a.stats.searchesReused, 0u);
}

TEST(ContactDetector, AFieldChangedAtTheSameAddressDropsWhatTheOldOneShowed)
{
    // A coarse cloth held clear of a sphere far below it; then a sphere poking 5 cm up through
    // the middle of its first quad, built at the same address. Told the field changed, the
    // detector finds the face contact a fresh one finds; its holds would have hidden it.
    const ClothModel m = coarseCloth(3, 2.f, 0.f);
    const Tri& t = m.rest.triangles[0];
    const Vec3f c = (m.rest.positions[t[0]] + m.rest.positions[t[1]] + m.rest.positions[t[2]]) * (1.f / 3.f);
    ContactDetectSettings s;
    s.thickness = 0.005f;
    alignas(SphereSdf) unsigned char storage[sizeof(SphereSdf)];
    ContactBuffer fresh;
    {
        const SphereSdf poke(c - Vec3f{0.f, 0.25f, 0.f}, 0.3f);
        ContactDetector(m, s).detect(m, poke, m.rest.positions.data(), fresh);
    }
    ASSERT_EQ(fresh.stats.faceContacts, 1u);
    for (const bool told : {false, true}) {
        ContactDetector d(m, s);
        ContactBuffer b;
        const Sdf* far = new (storage) SphereSdf({0.f, -5.f, 0.f}, 0.3f);
        for (int k = 0; k < 2; ++k) d.detect(m, *far, m.rest.positions.data(), b);
        EXPECT_EQ(b.stats.elementsHeldClear, m.edges.size() + m.rest.triangles.size());
        far->~Sdf();
        const Sdf* poke = new (storage) SphereSdf(c - Vec3f{0.f, 0.25f, 0.f}, 0.3f);
        ASSERT_EQ(static_cast<const void*>(poke), static_cast<const void*>(storage));
        if (told) d.fieldChanged();
        d.detect(m, *poke, m.rest.positions.data(), b);
        if (told) EXPECT_TRUE(sameBits(b, fresh));
        else EXPECT_EQ(b.stats.faceContacts, 0u) << "the stale holds hide the poke (why fieldChanged exists)";
        poke->~Sdf();
    }
}

TEST(ContactDetector, AStandingSearchStandsUntilACornerMovesPastItsAllowance)
{
    // One quad 6 mm over a plane (the shell's edge-and-face level 4.5 mm): every search finds
    // its element 1.5 mm above it, so it stands while each corner stays within 0.99 x 1.5 mm
    // (gradient bound 1) of where it was. Moved 0.98 of that, all 7 elements still stand;
    // 1.01 of it, every one is searched again.
    const float h = 0.006f, thickness = 0.005f;
    const ClothModel m = coarseCloth(2, 0.2f, h);
    const PlaneSdf plane({0.f, 1.f, 0.f}, 0.f);
    ContactDetectSettings s;
    s.thickness = thickness;
    s.culling = false; // no holds of culling's: the standing searches alone
    ContactDetector d(m, s);
    const std::size_t elements = m.edges.size() + m.rest.triangles.size();
    const float allow = 0.99f * (h - thickness * (1.f - s.elementSlack));
    std::vector<Vec3f> x = m.rest.positions;
    ContactBuffer b;
    d.detect(m, plane, x.data(), b);
    EXPECT_EQ(b.stats.searchesReused, 0u);
    EXPECT_EQ(b.stats.edgesSearched + b.stats.facesSearched, elements);
    d.detect(m, plane, x.data(), b);
    EXPECT_EQ(b.stats.searchesReused, elements);
    for (Vec3f& p : x) p.y = h - 0.98f * allow;
    d.detect(m, plane, x.data(), b);
    EXPECT_EQ(b.stats.searchesReused, elements);
    EXPECT_EQ(b.stats.edgeContacts + b.stats.faceContacts, 0u); // (the vertices are in their shell now)
    for (Vec3f& p : x) p.y = h - 1.01f * allow;
    d.detect(m, plane, x.data(), b);
    EXPECT_EQ(b.stats.searchesReused, 0u);
    EXPECT_EQ(b.stats.edgesSearched + b.stats.facesSearched, elements);
    // Off, nothing stands.
    s.reuseSearches = false;
    ContactDetector off(m, s);
    for (int k = 0; k < 2; ++k) off.detect(m, plane, x.data(), b);
    EXPECT_EQ(b.stats.searchesReused, 0u);
}
