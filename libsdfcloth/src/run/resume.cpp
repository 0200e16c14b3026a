#include <sdfcloth/run/resume.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <filesystem>
#include <limits>

namespace fs = std::filesystem;

namespace sdfcloth {

RunOverrides runOverrides(int frames, const std::string& format, const std::string& quality)
{
    RunOverrides v;
    if (frames > 0) v.emplace_back("frames", std::to_string(frames));
    if (!format.empty()) v.emplace_back("format", format);
    if (!quality.empty()) v.emplace_back("quality", quality);
    return v;
}

namespace {

int framesValue(const std::string& value, const std::string& what)
{
    // Digits only, as runOverrides writes them: no sign, no spaces, no exponent.
    const bool digits = !value.empty() && value.size() <= 10 &&
                        std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; });
    const long long n = digits ? std::stoll(value) : 0;
    if (n < 1 || n > std::numeric_limits<int>::max())
        throw FormatError(what + ": override 'frames' = '" + value + "' is not a frame count in [1, " +
                          std::to_string(std::numeric_limits<int>::max()) + "]");
    return int(n);
}

} // namespace

void applyRunOverrides(SceneDesc& scene, const RunOverrides& overrides, const std::string& what)
{
    for (const auto& [name, value] : overrides) {
        if (name == "frames") scene.frames = framesValue(value, what);
        else if (name == "format" && value == "obj") scene.output.format = OutputFormat::Obj;
        else if (name == "format" && value == "ply") scene.output.format = OutputFormat::Ply;
        else if (name == "quality") applyQualityPreset(scene, qualityPresetFromString(value), true);
        else throw FormatError(what + ": unknown override '" + name + "' = '" + value + "'");
    }
}

ResumePlan planResume(const std::string& dir, const std::string& scenePath, const RunOverrides& given, int frames)
{
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw IoError(dir + ": --resume: not a folder");
    const std::string cpPath = RunFolder::checkpointPath(dir);
    if (!fs::exists(cpPath, ec)) throw IoError(cpPath + ": no checkpoint to resume from (a run writes one at frame 0)");
    ResumePlan plan;
    plan.saved = readCheckpoint(cpPath);
    const Checkpoint& saved = plan.saved;
    // The run's own overrides, the end moved where asked.
    RunOverrides overrides = saved.key.overrides;
    const bool newEnd = frames > 0 && frames != saved.frames;
    if (newEnd) {
        const auto it = std::find_if(overrides.begin(), overrides.end(), [](const auto& p) { return p.first == "frames"; });
        if (it != overrides.end()) it->second = std::to_string(frames);
        else overrides.insert(overrides.begin(), {"frames", std::to_string(frames)});
    }
    for (const auto& g : given) {
        if (g.first == "frames") continue;
        if (std::find(saved.key.overrides.begin(), saved.key.overrides.end(), g) == saved.key.overrides.end()) {
            throw CheckpointError(CheckpointError::Kind::Mismatch,
                                  cpPath + ": --" + g.first + " " + g.second +
                                      " differs from the overrides the run was started with (leave it out to "
                                      "resume with the run's own)");
        }
    }
    plan.scenePath = scenePath.empty() ? saved.scenePath : scenePath;
    plan.scene = loadScene(plan.scenePath);
    applyRunOverrides(plan.scene, overrides, cpPath);
    plan.origin.scenePath = fs::absolute(plan.scenePath).lexically_normal().string();
    plan.origin.key = makeCheckpointKey(plan.scenePath, plan.scene, overrides);
    CheckpointKey expected = saved.key;
    expected.overrides = overrides;
    checkCheckpointKey(expected, plan.origin.key, cpPath + " (scene " + plan.scenePath + ")");
    if (newEnd && !(plan.scene.frames > saved.frame)) {
        throw CheckpointError(CheckpointError::Kind::Mismatch, cpPath + ": --frames " + std::to_string(frames) +
                                                                   ": the run is already at frame " +
                                                                   std::to_string(saved.frame) + " (give more to extend it)");
    }
    if (!newEnd && saved.frames != plan.scene.frames) {
        throw CheckpointError(CheckpointError::Kind::Mismatch, cpPath + ": the run has " + std::to_string(saved.frames) +
                                                                   " frames, the scene " + std::to_string(plan.scene.frames));
    }
    return plan;
}

} // namespace sdfcloth
