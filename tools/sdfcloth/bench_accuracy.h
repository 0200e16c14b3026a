// sdfcloth bench accuracy: what each accuracy knob buys and costs, measured on a scene
// (docs/benchmarks.md, "What accuracy costs").
//
//   sdfcloth bench accuracy [scene.json ...] -o report/ [--quick] [--repeats N] [--frames N] [--threads N]
//                           [--meshes [--mesh-dir DIR]]
//
// For every scene (default: data/scenes/drape-sphere.json, hard-box-edge.json, hard-cone.json,
// drag-plane.json)
// it runs a baseline (the scene as it is) and sweeps one knob at a time from it:
//   collider   the scene's first collider (an analytic solid) as itself, or sampled into a
//              narrow-band grid of N cells along the longest axis of its bounds (a plane: of the
//              cloth's reach) (32, 64, 128, 256, 512; --quick 32, 128), built with the simulation
//              (the collider's "sdf.sample")
//   sampler    that grid (128; --quick 32) read trilinearly or with the triquadratic B-spline
//   read path  that grid read through its NanoVDB copy or the OpenVDB tree
//   band       narrow band of 0.5, 1, 1.5, 3, 6 voxels each side and auto (shell + 3 outside, 3
//              inside) at grid 256 (--quick: auto, 0.5, 6 at 128)
//   contacts   vertex, vertex+edge, vertex+edge+face; optimizer pgd, frank-wolfe;
//   iterations 1, 2, 5, 10, 20, 40 (--quick 1, 5, 40); culling on, off;
//   warm start on, off (closest-point searches that go on from the last detection's point), at
//              the scene's iterations and at 1 and 2 (--quick: the scene's only);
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
//   meshes     (--meshes) team meshes baked with bakeMesh at 64, 128, 256 cells (--quick 32, 64) vs
//              the exact signed distance of the mesh (MeshSdf): RMS and max, mesh units and voxels,
//              sign errors, bake time; skipped with a message when the mesh folder is missing.
// Time: solver ms per frame (median over --repeats runs; the measurements are outside the
// timed steps), split into stages from that median run (detect, respond: the colliders'
// ColliderStats timers; solve: the rest of the step) and, for grids, the sampling ("bake") time.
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
    /// Also bake team meshes (stanford-bunny, fandisk, teapot) and measure them against their
    /// exact signed distance (report.md "Baked meshes", meshes.csv).
    bool meshes = false;
    std::string meshDir; ///< "": ../shared/data/meshes beside the source tree
    std::string commandLine; ///< recorded in report.md
};

/// The command (see the top of this file). `checkOutput` is the simulate command's
/// output-folder check.
int benchAccuracy(const AccuracyOptions& o, const std::function<void(const std::string&)>& checkOutput);

} // namespace sdfcloth::cli
