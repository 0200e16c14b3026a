// Per-frame numbers a simulation run records (metrics.csv): energies, the fastest vertex and
// a finiteness check, so a run that blows up says where and when.
//
// Not here yet: penetration depth and contact counts (the collider does not expose them).
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/vec.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace sdfcloth {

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
};

/// Measures `state` (frame and time from state.time; stepSeconds 0). `gravity` is the
/// acceleration the scene applies (m/s^2), zero when the scene has no gravity. Sums are in
/// double, in vertex order (deterministic). Throws ValueError when the state's arrays do not
/// match the model's vertex count.
FrameMetrics measureFrame(const ClothModel& model, const ClothState& state, Vec3f gravity);

/// metrics.csv: a header and one row per frame, kept in memory and written whole, atomically
/// (util/atomic_file.h), every `checkpointEvery` added rows and on flush(). A crash therefore
/// leaves a complete CSV up to the last checkpoint, never a torn row.
///
/// Columns: frame, time_s, step_seconds, kinetic_energy_j, potential_energy_j,
/// max_speed_m_per_s, non_finite, first_bad_vertex (empty when none).
class MetricsCsvWriter {
public:
    /// checkpointEvery < 1 means: write only on flush(). Nothing is written until a row is added.
    explicit MetricsCsvWriter(std::string path, int checkpointEvery = 20);

    /// Appends a row; rewrites the file when the checkpoint interval is reached.
    void add(const FrameMetrics& m);
    /// Writes the whole file now (IoError on failure).
    void flush();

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
