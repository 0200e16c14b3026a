// Checkpoints of a running simulation (`sdfcloth simulate` writes outdir/checkpoint.bin every
// output.checkpoint_every frames and on interrupt; `--resume outdir/` continues from it).
//
// A checkpoint holds everything the rest of the run depends on, bitwise: the ClothState (x, v,
// xPrev, time), the state every effect keeps between steps (Effect::saveState(): the
// colliders' run totals and contact warm starts; the other effects keep none), the metrics.csv
// text and the jitter
// meter's history, plus what the run was started from (the scene file's content hash, the
// hashes of the files it references, the command-line overrides) so a resume from a changed
// input is refused.
//
// File layout (native byte order; a resume is meant for the machine and build that wrote it):
//   8 bytes  magic "SDFCKPT\n"
//   u32      format version (kCheckpointVersion)
//   u32      0x01020304 (byte-order check)
//   u64      payload size P
//   P bytes  payload (encodeCheckpoint)
//   41 bytes contentHash(payload) ("xxh3-128:" + 32 hex digits)
// Written atomically (util/atomic_file.h): a kill leaves the previous checkpoint or the new one.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/util/errors.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sdfcloth {

struct SceneDesc;
class Solver;

constexpr std::uint32_t kCheckpointVersion = 4; // 4: colliders keep search results; 3: culling holds; 2: warm starts

/// A checkpoint file that cannot be used, and why.
class CheckpointError : public FormatError {
public:
    enum class Kind {
        Truncated, ///< shorter than its header says (a copy cut short)
        Corrupt,   ///< not a checkpoint, or its bytes do not match their hash
        Version,   ///< another format version or byte order
        Mismatch,  ///< valid, but for another scene, other inputs or other overrides
    };
    CheckpointError(Kind kind, const std::string& message) : FormatError(message), mKind(kind) {}
    Kind kind() const { return mKind; }

private:
    Kind mKind;
};

/// What a run was started from; a resume must match it exactly.
struct CheckpointKey {
    std::string sceneHash; ///< fileContentHash of the scene file
    /// Files the scene references (cloth mesh, .vdb colliders), as (path, content hash), in
    /// scene order.
    std::vector<std::pair<std::string, std::string>> inputs;
    /// Command-line overrides in effect, as (name, value), e.g. ("frames", "50"),
    /// ("format", "ply"); only those given.
    std::vector<std::pair<std::string, std::string>> overrides;
};

/// One effect's saved state (Effect::name() and Effect::saveState()), in solver order.
struct EffectState {
    std::string name;
    std::string data;
};

struct Checkpoint {
    std::string scenePath; ///< the scene file, absolute, when the run started
    CheckpointKey key;
    int frames = 0;        ///< frames the whole run simulates
    int frame = 0;         ///< frames completed: the state is the one after step `frame`
    int framesWritten = 0; ///< frame files written up to and including `frame`
    ClothState state;
    std::vector<EffectState> effects;
    std::string metricsCsv;        ///< metrics.csv text, rows for frames 0 .. frame
    std::uint64_t metricsRows = 0; ///< rows in it
    std::string jitter;            ///< JitterMeter::saveState(); empty without a meter
};

/// The payload bytes (without header and hash) and back. decodeCheckpoint throws
/// CheckpointError (Corrupt) naming `what` when the bytes do not decode.
std::string encodeCheckpoint(const Checkpoint& c);
Checkpoint decodeCheckpoint(std::string_view payload, const std::string& what);

/// The whole file's bytes (header, payload, hash) and back. parseCheckpointFile throws
/// CheckpointError: Truncated, Corrupt (bad magic, hash mismatch, trailing bytes) or Version.
std::string checkpointFileBytes(const Checkpoint& c);
Checkpoint parseCheckpointFile(std::string_view bytes, const std::string& what);

/// Writes `path` atomically (IoError when it cannot).
void writeCheckpoint(const std::string& path, const Checkpoint& c);
/// Reads `path`: IoError when missing or unreadable, else as parseCheckpointFile.
Checkpoint readCheckpoint(const std::string& path);

/// The key of a run of `scene` (loaded from scenePath) with these overrides: hashes the scene
/// file and every file it references (IoError when one cannot be read).
CheckpointKey makeCheckpointKey(const std::string& scenePath, const SceneDesc& scene,
                                std::vector<std::pair<std::string, std::string>> overrides);

/// Throws CheckpointError (Mismatch) saying what differs when `now` is not `saved`.
void checkCheckpointKey(const CheckpointKey& saved, const CheckpointKey& now, const std::string& what);

/// Every effect's name and saveState(), in solver order.
std::vector<EffectState> saveEffectStates(const Solver& solver);
/// Restores them into a solver built from the same scene: CheckpointError (Mismatch) when the
/// effect list differs, FormatError when an effect refuses its bytes.
void restoreEffectStates(const Solver& solver, const std::vector<EffectState>& states, const std::string& what);

} // namespace sdfcloth
