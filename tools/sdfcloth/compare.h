// sdfcloth compare: one scene, once per contact response, side by side (the paper's experiment
// as numbers, method.md section 5).
//
//   sdfcloth compare scene.json -o out/ [--responses pbd,velocity,split] [--frames N] [--threads N] [--quiet]
//
// Runs the scene once per response, every collider's response replaced, each into
// out/<response>/ (frames, metrics.csv, jitter.csv: what `sdfcloth simulate` writes), then
// prints a table of the jitter measures over the scene's metrics.jitter window (RMS and peak
// normal motion, RMS phi second difference, max penetration, mean tangential motion, ms/frame)
// with the ratios velocity/split and pbd/split, and writes out/compare.csv, out/compare.md and
// out/compare.png (tools/plot/plot_compare.py with /usr/bin/python3 + matplotlib; when those
// are missing it says so and the CSV and Markdown are still written, exit 0). The scene must
// have a collider and a metrics.jitter block.
#pragma once

#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/jitter.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sdfcloth::cli {

/// What one run of a scene reported back (filled by the simulate command).
struct RunReport {
    int simulated = 0;          ///< frames stepped
    double stepSeconds = 0.0;   ///< wall-clock time in Solver::step, s
    std::optional<JitterSummary> jitter; ///< when the scene has metrics.jitter
};

/// Runs `scene` into the folder `output` (frames, metrics.csv, jitter.csv), quietly; returns an
/// exit code (kExitOk, kExitInterrupted) and fills *report. Errors throw.
using RunSceneFn = std::function<int(const SceneDesc& scene, const std::string& output, RunReport* report)>;

struct CompareOptions {
    std::string scene;
    std::string output;
    std::string responses = "pbd,velocity,split"; ///< comma-separated, each once
    int frames = 0;   ///< 0: the scene's
    int threads = 0;
    bool quiet = false;
    std::string commandLine; ///< recorded in compare.md
};

/// "pbd,velocity" -> {Pbd, Velocity}. Throws ValueError naming a bad or repeated entry.
std::vector<ContactResponse> parseResponses(const std::string& list);

/// The compare command (see the top of this file). `checkOutput` is the simulate command's
/// output-folder check (the folder, or its parent, must exist).
int compare(const CompareOptions& o, const RunSceneFn& run,
            const std::function<void(const std::string&)>& checkOutput);

/// The one-line summary `simulate` prints for a run with a jitter meter.
std::string jitterLine(const JitterSummary& s);

} // namespace sdfcloth::cli
