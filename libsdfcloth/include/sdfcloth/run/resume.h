// Resuming a run folder (run/run_folder.h) from its checkpoint, and the overrides a run is
// started with: everything `sdfcloth simulate --resume out/` checks before it steps a frame.
// A resume continues the run bitwise, so it refuses any input that differs from the run's
// start: the scene file, a file it references, an override; only the run's end may move.
#pragma once

#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/run/run_folder.h>
#include <sdfcloth/scene/scene.h>

#include <string>
#include <utility>
#include <vector>

namespace sdfcloth {

/// Overrides of a scene a run is started with, as (name, value), in the order runOverrides
/// lists them, only those given; a checkpoint stores them (CheckpointKey::overrides).
///   "frames"   scene.frames, an integer >= 1
///   "format"   output.format: "obj" or "ply"
///   "quality"  a preset name (qualityPresetFromString): applyQualityPreset, every knob of the
///              preset winning over the scene's own (overrideFile), as a command line wins
using RunOverrides = std::vector<std::pair<std::string, std::string>>;

/// The overrides list of the given values: frames 0, empty format and quality are "not given".
RunOverrides runOverrides(int frames, const std::string& format, const std::string& quality);

/// Applies `overrides` to a loaded scene. FormatError naming `what` for an unknown name or a
/// value it cannot take.
void applyRunOverrides(SceneDesc& scene, const RunOverrides& overrides, const std::string& what);

/// A checked resume: what the run continues from, and the scene it continues with.
struct ResumePlan {
    Checkpoint saved;         ///< dir/checkpoint.bin
    std::string scenePath;    ///< the scene resumed: as given, else the checkpoint's
    SceneDesc scene;          ///< loaded from scenePath, the run's overrides applied
    RunFolder::Origin origin; ///< absolute scene path and key, as the resumed run checkpoints
    /// The run is at its last frame already: nothing to step.
    bool complete() const { return saved.frame == scene.frames; }
};

/// Reads dir/checkpoint.bin and checks a resume of it:
/// - scenePath: the scene file ("" : the one the checkpoint names); it and every file it
///   references must hash as when the run started;
/// - given: overrides given again; each must be one the run was started with ("frames"
///   excepted, see below);
/// - frames: 0 keeps the run's end; else the run's new end, which must lie beyond the
///   checkpoint's frame (it extends a finished run; the frames before are the same either way).
/// IoError: `dir` is not a folder or holds no checkpoint, or an input cannot be read;
/// CheckpointError: a damaged checkpoint (its Kind) or anything above that differs (Mismatch);
/// the scene's own load errors.
ResumePlan planResume(const std::string& dir, const std::string& scenePath, const RunOverrides& given, int frames);

} // namespace sdfcloth
