// sdfcloth bench accuracy: what each accuracy knob buys and costs, measured on a scene
// (README "What accuracy costs").
//
//   sdfcloth bench accuracy [scene.json ...] -o report/ [--quick] [--repeats N] [--frames N] [--threads N]
//
// For every scene (default: data/scenes/drape-sphere.json, hard-box-edge.json, hard-cone.json,
// drag-plane.json)
// it runs a baseline (the scene as it is) and sweeps one knob at a time from it:
//   collider   the scene's first collider (an analytic solid) as itself, or sampled into a
//              narrow-band grid of N cells along the longest axis of its bounds (a plane: of the
//              cloth's reach) (32, 64, 128, 256; --quick 32, 128)
//   sampler    that grid (128; --quick 32) read trilinearly or with the triquadratic B-spline
//   contacts   vertex, vertex+edge, vertex+edge+face; optimizer pgd, frank-wolfe;
//   iterations 1, 2, 5, 10, 20, 40 (--quick 1, 5, 40); culling on, off;
//   substeps   1, 2, 5, 10, 20 (--quick 1, 5, 20); response pbd, velocity, split
// then a few combinations (substeps x iterations, grid x substeps; --quick: fewer, no grids) and the three quality
// presets, which together give the Pareto front of time against solution error.
//
// Accuracy is measured against references that do not share the code path under test:
//   sdf        grid value vs the exact analytic value on points within one contact thickness of
//              the surface (RMS and max, m and voxels);
//   pen        true-surface penetration: the exact solids (every static analytic collider)
//              against a dense barycentric sampling of every cloth triangle (sim/penetration.h),
//              max over the run;
//   solution   RMS vertex distance of the last frame from a reference run (analytic colliders,
//              20 substeps, vertex+edge+face, 40 iterations; the scene's other settings);
//   jitter     RMS normal motion of the contact vertices (sim/jitter.h) when the scene has
//              metrics.jitter.
// Time: solver ms per frame (median over --repeats runs; the measurements are outside the
// timed steps) and, for grids, the sampling ("bake") time.
//
// Writes report/report.csv (one row per knob value), report/report.md (tables per scene and
// knob, the Pareto front, the presets and whether each lies on or within 10% of its scene's
// front) and report/*.png (tools/plot/plot_accuracy.py; without python3-matplotlib it says so
// and the CSV and Markdown are still written).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace sdfcloth::cli {

struct AccuracyOptions {
    std::vector<std::string> scenes; ///< empty: the four reference scenes
    std::string output;
    bool quick = false;
    int repeats = 0; ///< 0: 3, --quick 1
    int frames = 0;  ///< 0: the scene's (--quick: at most 120)
    int threads = 0;
    bool quiet = false;
    std::string commandLine; ///< recorded in report.md
};

/// The command (see the top of this file). `checkOutput` is the simulate command's
/// output-folder check.
int benchAccuracy(const AccuracyOptions& o, const std::function<void(const std::string&)>& checkOutput);

} // namespace sdfcloth::cli
