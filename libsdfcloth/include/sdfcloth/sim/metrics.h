// Per-frame numbers a simulation run records (metrics.csv): energies, the fastest vertex, a
// finiteness check (so a run that blows up says where and when), and the colliders' contact
// counts and penetration depths from their most recent detection.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace sdfcloth {

class ColliderEffect;

/// firstBadVertex when every vertex is finite.
constexpr std::uint32_t kNoBadVertex = std::numeric_limits<std::uint32_t>::max();

struct FrameMetrics {
    int frame = 0;             ///< frame index (0: the rest state)
    double time = 0.0;         ///< simulated time at the end of the frame, s
    double stepSeconds = 0.0;  ///< wall-clock time of the frame's step, s (set by the caller)
    double kineticEnergy = 0.0;   ///< J, sum of m |v|^2 / 2 over finite vertices
    double potentialEnergy = 0.0; ///< J, gravity: sum of -m g.x over finite vertices (0 at y = 0
                                  ///< for g along -y); 0 without gravity
    float maxSpeed = 0.f;         ///< m/s, over finite vertices
    std::size_t nonFinite = 0;    ///< vertices whose position or velocity is NaN or inf
    std::uint32_t firstBadVertex = kNoBadVertex; ///< lowest such vertex index

    // Contacts, summed over the colliders, from each one's most recent detection (the last
    // substep of the frame; ColliderEffect::stats()). All 0 without colliders and at frame 0.
    std::size_t contacts = 0;        ///< kept contacts: vertex + edge + face
    std::size_t vertexContacts = 0;
    std::size_t edgeContacts = 0;
    std::size_t faceContacts = 0;
    std::size_t culled = 0;          ///< edges + faces skipped by the bounding-sphere test
    float maxPenetration = 0.f;      ///< m, max over colliders of max(0, thickness - phi)
    float meanPenetration = 0.f;     ///< m, mean of the same over all kept contacts
    std::size_t contactOverflow = 0; ///< contacts dropped (max_contacts) since the start of the run
};

/// Measures `state` (frame and time from state.time; stepSeconds 0). `gravity` is the
/// acceleration the scene applies (m/s^2), zero when the scene has no gravity. Sums are in
/// double, in vertex order (deterministic). Throws ValueError when the state's arrays do not
/// match the model's vertex count.
FrameMetrics measureFrame(const ClothModel& model, const ClothState& state, Vec3f gravity);

/// Fills the contact fields of `m` from the colliders' stats(): counts and overflow summed,
/// maxPenetration the largest, meanPenetration the contact-weighted mean of the colliders'
/// means. Leaves the other fields alone; with no colliders the contact fields become 0.
void addContactMetrics(FrameMetrics& m, const std::vector<const ColliderEffect*>& colliders);

/// metrics.csv: a header and one row per frame, kept in memory and written whole, atomically
/// (util/atomic_file.h), every `checkpointEvery` added rows and on flush(). A crash therefore
/// leaves a complete CSV up to the last checkpoint, never a torn row.
///
/// Columns: frame, time_s, step_seconds, kinetic_energy_j, potential_energy_j,
/// max_speed_m_per_s, non_finite, first_bad_vertex (empty when none), contacts,
/// vertex_contacts, edge_contacts, face_contacts, culled, max_penetration_m,
/// mean_penetration_m, contact_overflow.
class MetricsCsvWriter {
public:
    /// checkpointEvery < 1 means: write only on flush(). Nothing is written until a row is added.
    explicit MetricsCsvWriter(std::string path, int checkpointEvery = 20);

    /// Appends a row; rewrites the file when the checkpoint interval is reached.
    void add(const FrameMetrics& m);
    /// Writes the whole file now (IoError on failure).
    void flush();
    /// Replaces the rows with `text` (header + `rows` rows, as text() returned them), e.g. from a
    /// checkpoint; writes nothing yet. ValueError when `text` does not start with header().
    void restore(std::string text, std::size_t rows);

    const std::string& path() const { return mPath; }
    std::size_t rows() const { return mRows; }
    /// The CSV text so far (header + rows).
    const std::string& text() const { return mText; }

    static const char* header();

private:
    std::string mPath;
    int mEvery;
    std::size_t mRows = 0;
    std::size_t mSinceFlush = 0;
    std::string mText;
};

} // namespace sdfcloth
