// sdfcloth robustness: the stability suite (docs/robustness.md).
//
//   sdfcloth robustness [cases.json] [--case NAME]... [--frames-scale f] [-o outdir] [--threads N]
//                       [--doc docs/robustness.md]
//
// cases.json (default tests/hard/cases.json of the source tree) lists hard cases, each a scene
// file (runnable on its own with `sdfcloth simulate`) plus what to assert. For every selected
// case the runner builds the scene through the library (parseScene, buildSimulation; no
// subprocess), steps it frame by frame and measures:
//   nan        vertices whose x or v is NaN or inf (a case stops at the first such frame);
//   pen        true-surface penetration: max over the cloth's triangles, sampled densely
//              (sim/penetration.h), of the depth below the *exact* surface of every collider: the
//              analytic shape for analytic and sampled colliders, MeshSdf of the mesh for baked
//              ones. In m and in voxels of the collider's grid; bound thickness + 0.5 voxel;
//   through    vertices below the case's min_y_m (a cloth that passed through a thin plate sits
//              outside the solid, so penetration alone cannot see tunneling);
//   drift      energy drift over the rest window, % = 100 (E_end - E_start) / (M |g| H):
//              E = kinetic + gravitational (sim/metrics.h), M the free vertices' mass, H the
//              diagonal of the cloth's rest bounding box. Positive = energy gained;
//   jitter     RMS normal motion of the contact vertices per frame over the rest window
//              (sim/jitter.h, against the case's collider), and for long runs the same over an
//              early and a late window (late <= early x jitter_growth).
// Writes outdir/robustness.csv and outdir/robustness.md atomically, prints the table, and
// exits 0 when every case met its expectation (PASS, or FAIL for a case marked
// "expect": "fail" with its reason), 1 otherwise, 2 for an invalid case file or scene (the
// message names the file and key), 77 when every selected case was skipped (a "shared" case
// without ../shared/data/meshes). --doc also puts the table into a page, between its
// "<!-- robustness table: begin -->" and "<!-- robustness table: end -->" lines.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace sdfcloth::cli {

struct RobustnessOptions {
    std::string cases;              ///< "": tests/hard/cases.json of the source tree
    std::vector<std::string> only;  ///< --case: run only these (each must exist)
    double framesScale = 1.0;       ///< > 0: frames and window times are scaled by it
    std::string output = "robustness"; ///< report folder
    int threads = 0;
    bool quiet = false;
    std::string doc;         ///< --doc page.md: also rewrite its table section (docs/robustness.md)
    /// --doc-section: the section's markers are "<!-- NAME: begin -->" ... "<!-- NAME: end -->".
    std::string docSection = "robustness table";
    std::string commandLine; ///< recorded with the table
};

/// The command (see the top of this file). `checkOutput` is the simulate command's
/// output-folder check.
int robustness(const RobustnessOptions& o, const std::function<void(const std::string&)>& checkOutput);

} // namespace sdfcloth::cli
