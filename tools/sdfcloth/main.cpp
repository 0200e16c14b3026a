// sdfcloth: run a cloth scene (docs/scene-format.md) and write its frames.
//
//   sdfcloth simulate scene.json -o out/                 frames + metrics.csv into out/
//   sdfcloth simulate scene.json -o out/ --frames 50 --format ply --threads 4
//   sdfcloth simulate scene.json --explain               the solver's effect list, no run
//   sdfcloth simulate scene.json -o out/ --quality draft  a quality preset (docs/scene-format.md)
//   sdfcloth compare scene.json -o out/                  once per contact response (compare.h)
//   sdfcloth bench accuracy [scene.json ...] -o report/  accuracy vs time (bench_accuracy.h)
//   sdfcloth robustness [cases.json] -o report/          the stability suite (robustness.h)
//
// simulate writes out/frame.0000.<fmt> (the rest state), then every output.every-th frame
// (frame.0002, frame.0004, ... for every = 2) and the last frame, each atomically, and out/metrics.csv (one row per
// simulated frame, frame 0 included; rewritten every few frames so a crash leaves a complete
// file). out/ is created when missing; its parent must exist. --frames overrides the scene's
// "frames", --format its output.format. A progress bar with an ETA goes to stderr on a terminal.
// A frame with a NaN or infinite vertex stops the run before that frame is written.
// Resumable runs: out/checkpoint.bin (run/checkpoint.h) is written atomically at frame 0, every
// output.checkpoint_every frames, on Ctrl-C and at the end; `sdfcloth simulate --resume out/
// [scene.json]` continues from it (the scene from the checkpoint unless given; either way its
// content hash, the files it references and the overrides must match) and writes bitwise the
// frames, metrics.csv (but its wall-clock step_seconds) and jitter.csv of an uninterrupted run.
// metrics.csv has each frame's contact counts and penetration depths (sim/metrics.h); when a
// collider dropped contacts because its max_contacts was reached, the run ends with one warning
// on stderr naming the collider(s). A scene with a metrics.jitter block also gets out/jitter.csv
// (sim/jitter.h, written like metrics.csv) and a one-line jitter summary over its window.
//
// Exit codes: 0 ok, 1 bad input (unreadable or invalid scene, with the key path; a simulation
// that went non-finite; an output that cannot be written), 2 bad usage, 130 interrupted (Ctrl-C;
// the frames written so far and metrics.csv up to the last frame stay).
#include "cli_checks.h"
#include "cli_common.h"
#include "bench_accuracy.h"
#include "compare.h"
#include "robustness.h"

#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/run/resume.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/run/run_folder.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/scene/wedge.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/version.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sdfcloth;

namespace {

struct SimulateOptions {
    std::string scene;
    std::string output;
    int frames = 0; // 0: the scene's
    std::string format; // "": the scene's
    int threads = 0;
    bool quiet = false;
    bool explain = false;
    std::string resume; // --resume: the output folder of the run to continue
    std::string quality; // --quality: "" (the scene's), draft, production, hero
    bool overwrite = false; // --overwrite: an earlier run's files in the output folder are removed first
};

/// A run that writes checkpoints (simulate; compare's runs do not), and the checkpoint it
/// continues from, if any.
struct Checkpointing {
    RunFolder::Origin origin;
    const Checkpoint* from = nullptr;
};

/// The command-line overrides of a run, as stored in its checkpoint.
RunOverrides overridesOf(const SimulateOptions& o) { return runOverrides(o.frames, o.format, o.quality); }

double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string formatDuration(double s)
{
    char buf[32];
    if (s < 60.0) std::snprintf(buf, sizeof buf, "%.0fs", s);
    else if (s < 3600.0) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
    else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), (int(s) / 60) % 60);
    return buf;
}

/// The output folder: must be a folder (or not exist yet, with an existing parent).
void checkOutputFolder(const std::string& out)
{
    std::error_code ec;
    const fs::path p(out);
    if (fs::exists(p, ec)) {
        if (!fs::is_directory(p, ec)) throw IoError(out + ": output exists and is not a folder");
        return;
    }
    fs::path parent = p.lexically_normal();
    if (!parent.has_filename()) parent = parent.parent_path(); // "out/" -> "out"
    parent = parent.parent_path();
    if (parent.empty()) parent = ".";
    if (!fs::is_directory(parent, ec)) {
        throw IoError(out + ": parent folder '" + parent.string() + "' of the output folder does not exist");
    }
}

/// simulate's output folder: as checkOutputFolder, and holding no earlier run's files unless
/// they are to be replaced (a new run would leave the old one's later frames beside its own).
void checkSimulateOutput(const std::string& out, bool overwrite)
{
    checkOutputFolder(out);
    const std::vector<std::string> old = RunFolder::runFiles(out);
    if (old.empty() || overwrite) return;
    const auto frames = std::count_if(old.begin(), old.end(), [](const std::string& n) { return n.rfind("frame.", 0) == 0; });
    std::string what;
    for (const char* f : {"metrics.csv", "jitter.csv", "checkpoint.bin"})
        if (std::find(old.begin(), old.end(), f) != old.end()) what += std::string(what.empty() ? "" : ", ") + f;
    if (frames) what += (what.empty() ? "" : ", ") + std::to_string(frames) + " frame file" + (frames == 1 ? "" : "s");
    if (what.empty()) what = "temp files of an interrupted write";
    throw IoError(out + ": holds an earlier run (" + what +
                  "): --overwrite replaces it (removing those files only), --resume " + out + " continues it");
}

/// One warning for every collider that dropped contacts (max_contacts reached) during the run.
void warnContactOverflow(const Simulation& sim)
{
    std::string which;
    for (std::size_t i = 0; i < sim.colliders.size(); ++i) {
        const ColliderEffect* c = sim.colliders[i];
        const std::size_t dropped = c ? c->stats().overflowTotal : 0;
        if (dropped == 0) continue;
        which += std::string(which.empty() ? "" : "; ") + "effects.colliders[" + std::to_string(i) + "] ('" +
                 c->settings().label + "', max_contacts " + std::to_string(c->settings().detect.maxContacts) + "): " +
                 std::to_string(dropped) + " contact" + (dropped == 1 ? "" : "s") + " dropped";
    }
    if (which.empty()) return;
    std::fprintf(stderr,
                 "sdfcloth: warning: contact buffer full: %s over the run; the dropped contacts had no response. "
                 "Raise max_contacts in the scene (0: no limit).\n",
                 which.c_str());
}

int runScene(const SimulateOptions& o, const SceneDesc& scene, std::chrono::steady_clock::time_point tStart,
             cli::RunReport* report, const Checkpointing* cp = nullptr);

/// `simulate --resume out/`: the checkpoint checked against the scene (given or stored) and
/// the overrides (planResume), then the run continued from it.
int resume(const SimulateOptions& o, std::chrono::steady_clock::time_point tStart)
{
    const ResumePlan plan = planResume(o.resume, o.scene, overridesOf(o), o.frames);
    if (plan.complete()) {
        if (!o.quiet)
            std::printf("sdfcloth: %s: the run is complete (%d frames); nothing to resume\n", o.resume.c_str(),
                        plan.saved.frames);
        return cli::kExitOk;
    }
    const Checkpointing cp{plan.origin, &plan.saved};
    SimulateOptions ro = o;
    ro.scene = plan.scenePath;
    ro.output = o.resume;
    return runScene(ro, plan.scene, tStart, nullptr, &cp);
}

int simulate(const SimulateOptions& o)
{
    const auto tStart = std::chrono::steady_clock::now();
    if (!o.resume.empty()) return resume(o, tStart);
    if (!o.explain) checkSimulateOutput(o.output, o.overwrite); // before a long load; nothing is created yet

    SceneDesc scene = loadScene(o.scene);
    applyRunOverrides(scene, overridesOf(o), o.scene);
    if (o.explain) return runScene(o, scene, tStart, nullptr);
    Checkpointing cp;
    cp.origin.scenePath = fs::absolute(o.scene).lexically_normal().string();
    cp.origin.key = makeCheckpointKey(o.scene, scene, overridesOf(o));
    return runScene(o, scene, tStart, nullptr, &cp);
}

/// Builds and runs `scene` into o.output (o.scene names it in messages; o.frames and o.format
/// are already applied). Fills *report when given.
int runScene(const SimulateOptions& o, const SceneDesc& scene, std::chrono::steady_clock::time_point tStart,
             cli::RunReport* report, const Checkpointing* cp)
{
    if (o.explain) {
        const Simulation sim = buildSimulation(scene);
        if (!sim.solver) throw ValueError(o.scene + ": the scene built no solver");
        std::printf("%s", sim.solver->explain().c_str());
        return cli::kExitOk;
    }
    Run run(scene);
    const Simulation& sim = run.simulation();
    if (cli::interrupted()) throw InterruptedError("while loading the scene");
    // The earlier run goes only now, once the scene has loaded and built: bad input loses nothing.
    if (o.overwrite && !(cp && cp->from)) RunFolder::removeRun(o.output);
    std::optional<RunFolder> folder;
    if (cp && cp->from) folder.emplace(run, o.output, cp->origin, *cp->from);
    else if (cp) folder.emplace(run, o.output, cp->origin);
    else folder.emplace(run, o.output, std::nullopt);

    cli::ProgressBar bar("sdfcloth", !o.quiet);
    const ProgressCallback progress = bar.callback();
    const int frames = scene.frames;
    const int first = folder->firstFrame() + 1; // the first frame stepped here
    const int digits = int(std::to_string(frames).size());
    const auto tSim = std::chrono::steady_clock::now();
    double stepTotal = 0.0;
    const auto onFrame = [&](std::string_view, float fraction) {
        const int k = run.frame();
        stepTotal += run.last().stepSeconds;
        const double elapsed = secondsSince(tSim);
        char stage[96];
        // Fixed width, so a shorter stage never leaves characters of the last one behind.
        std::snprintf(stage, sizeof stage, "frame %*d/%d, ETA %-6s", digits, k, frames,
                      formatDuration(elapsed / (k - first + 1) * (frames - k)).c_str());
        return progress(stage, fraction);
    };
    bool complete;
    try {
        complete = runToEnd(run, *folder, onFrame);
    } catch (...) {
        bar.finish();
        throw;
    }
    bar.finish();
    warnContactOverflow(sim);
    const int simulated = run.frame();
    const FrameMetrics& last = run.last();
    JitterMeter* const jitter = run.jitter();
    if (!complete) {
        const int written = folder->framesWritten();
        std::fprintf(stderr,
                     "sdfcloth: interrupted at frame %d/%d; %d frame file%s and metrics.csv up to frame %d are in %s\n",
                     simulated, frames, written, written == 1 ? "" : "s", simulated, o.output.c_str());
        return cli::kExitInterrupted;
    }
    if (report) {
        report->simulated = simulated;
        report->stepSeconds = stepTotal;
        if (jitter) report->jitter = jitter->summary();
    }
    if (o.quiet) return cli::kExitOk;

    const ClothModel& model = run.model();
    const double wall = secondsSince(tStart);
    std::printf("sdfcloth %s: %s -> %s\n", SDFCLOTH_VERSION_STRING, o.scene.c_str(), o.output.c_str());
    std::printf("  cloth     %zu vertices, %zu triangles, %zu effects\n", model.vertexCount(), model.rest.triangles.size(),
                sim.solver->effects().size());
    std::printf("  frames    %d simulated (%.4g s at %g Hz, %d substeps), %d written as %s (every %d) + metrics.csv\n",
                simulated, simulated * double(sim.frameDt), scene.frameRateHz, scene.substeps, folder->framesWritten(),
                toString(scene.output.format), std::max(1, scene.output.every));
    if (first > 1) std::printf("  resumed   from checkpoint.bin at frame %d\n", first - 1);
    if (!sim.colliders.empty()) {
        // Shell depth: max(0, thickness - phi) at contacts (docs/scene-format.md, "metrics.csv");
        // over the thickness is inside the solid.
        std::printf("  contacts  %zu collider%s; last frame %zu contacts (%zu vertex, %zu edge, %zu face), shell "
                    "depth max %.3g m, mean %.3g m\n",
                    sim.colliders.size(), sim.colliders.size() == 1 ? "" : "s", last.contacts, last.vertexContacts,
                    last.edgeContacts, last.faceContacts, double(last.maxPenetration), double(last.meanPenetration));
    }
    if (jitter) std::printf("  %s\n", cli::jitterLine(jitter->summary()).c_str());
    std::printf("  time      wall %.2f s, stepping %.2f s, %.2f ms/frame\n", wall, stepTotal,
                simulated >= first ? 1e3 * stepTotal / (simulated - first + 1) : 0.0);
    std::printf("  output    %s\n", o.output.c_str());
    return cli::kExitOk;
}

} // namespace

int main(int argc, char** argv)
{
    SimulateOptions o;
    CLI::App app{"sdfcloth: XPBD cloth simulation against signed distance fields"};
    app.set_version_flag("--version", std::string("sdfcloth ") + SDFCLOTH_VERSION_STRING);
    app.require_subcommand(1, 1);

    CLI::App* sim = app.add_subcommand("simulate", "Run a scene file and write its frames and metrics.csv");
    sim->add_option("scene", o.scene,
                    "Scene file (JSON, docs/scene-format.md); with --resume optional (default: the one the "
                    "checkpoint names), and it must be unchanged");
    sim->add_option("-o,--output", o.output, "Output folder (created if missing; its parent must exist)");
    CLI::Option* resumeOption = sim->add_option("--resume", o.resume,
                    "Continue the run in this output folder from its checkpoint.bin (written every "
                    "output.checkpoint_every frames, on Ctrl-C and at the end): same frames, bitwise, as an "
                    "uninterrupted run. The scene, the files it references and --format/--quality must be as "
                    "when the run started (exit 1 otherwise); the overrides are taken from the checkpoint. "
                    "--frames N moves the run's end: a finished run is extended to frame N");
    sim->add_option("--frames", o.frames, "Frames to simulate (default: the scene's \"frames\")")
        ->check(cli::positiveInteger());
    sim->add_option("--format", o.format, "Frame file format (default: the scene's output.format)")
        ->check(CLI::IsMember({"obj", "ply"}));
    sim->add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(cli::nonNegativeInteger());
    sim->add_flag("-q,--quiet", o.quiet, "No progress bar, no summary");
    sim->add_flag("--overwrite", o.overwrite,
                  "Replace an earlier run in the output folder: its frames, metrics.csv, jitter.csv and "
                  "checkpoint.bin are removed (nothing else) once the scene has loaded")
        ->excludes(resumeOption);
    sim->add_flag("--explain", o.explain, "Print the solver's effect list with parameters, then exit");
    sim->add_option("--quality", o.quality,
                    "Quality preset: substeps and every collider's contacts, search and response together "
                    "(docs/scene-format.md \"quality\"); overrides the scene's own keys")
        ->check(CLI::IsMember({"draft", "production", "hero"}));

    cli::CompareOptions co;
    CLI::App* cmp = app.add_subcommand("compare", "Run a scene once per contact response and compare their jitter");
    cmp->add_option("scene", co.scene, "Scene file with a metrics.jitter block (docs/scene-format.md)")->required();
    cmp->add_option("-o,--output", co.output, "Output folder: <response>/ runs, compare.csv/.md/.png")->required();
    cmp->add_option("--responses", co.responses, "Comma-separated contact responses (default: pbd,velocity,split)")
        ->check([](const std::string& v) {
            try {
                cli::parseResponses(v);
            } catch (const std::exception& e) {
                return std::string(e.what());
            }
            return std::string();
        });
    cmp->add_option("--frames", co.frames, "Frames to simulate (default: the scene's \"frames\")")
        ->check(cli::positiveInteger());
    cmp->add_option("--threads", co.threads, "Worker threads (0: all cores)")->check(cli::nonNegativeInteger());
    cmp->add_flag("-q,--quiet", co.quiet, "No progress, no table (the files are still written)");
    cli::AccuracyOptions ao;
    CLI::App* bench = app.add_subcommand("bench", "Measurements of the solver itself");
    bench->require_subcommand(1, 1);
    CLI::App* acc = bench->add_subcommand("accuracy", "What each accuracy knob buys and costs (bench_accuracy.h)");
    acc->add_option("scenes", ao.scenes, "Scene files (default: drape-sphere, hard-box-edge, hard-cone, drag-plane)");
    acc->add_option("-o,--output", ao.output, "Report folder: report.csv, report.md, *.png")->required();
    acc->add_flag("--quick", ao.quick, "Fewer values, at most 120 frames, 1 repeat (under 2 minutes on 2 cores)");
    acc->add_option("--repeats", ao.repeats, "Timed runs per setting, median (default 3, --quick 1)")
        ->check(cli::positiveInteger());
    acc->add_option("--frames", ao.frames, "Frames per run (default: the scene's; --quick at most 120)")
        ->check(cli::positiveInteger());
    acc->add_option("--threads", ao.threads, "Worker threads (0: all cores)")->check(cli::nonNegativeInteger());
    acc->add_flag("-q,--quiet", ao.quiet, "No progress, no summary (the files are still written)");
    acc->add_flag("--meshes", ao.meshes, "Also bake team meshes and measure them against their exact distance");
    acc->add_option("--mesh-dir", ao.meshDir, "Where the meshes are (default ../shared/data/meshes)");
    cli::RobustnessOptions ro;
    CLI::App* rob = app.add_subcommand("robustness", "The stability suite: hard cases and their figures (robustness.h)");
    rob->add_option("cases", ro.cases, "Case file (default: tests/hard/cases.json of the source tree)");
    rob->add_option("--case", ro.only, "Run only this case (repeatable)");
    rob->add_option("--frames-scale", ro.framesScale, "Scale every case's frames and windows by this (default 1)")
        ->check(cli::positiveNumber());
    rob->add_option("-o,--output", ro.output, "Report folder: robustness.csv, robustness.md (default: robustness)");
    rob->add_option("--threads", ro.threads, "Worker threads (0: all cores)")->check(cli::nonNegativeInteger());
    rob->add_flag("-q,--quiet", ro.quiet, "No progress, no table (the files are still written)");
    rob->add_option("--doc", ro.doc, "Also write the table into this page's marked section (docs/robustness.md)");
    rob->add_option("--doc-section", ro.docSection,
                    "The --doc page's section: between <!-- NAME: begin --> and <!-- NAME: end --> (default: robustness table)");
    std::string wedgeScene, wedgeOut, wedgeCommand = "sdfcloth", wedgeFlags;
    std::vector<std::string> wedgeVary;
    bool wedgeOverwrite = false, wedgeQuiet = false;
    CLI::App* wedge = app.add_subcommand(
        "wedge", "Write one scene per combination of varied keys, a manifest of simulate commands (one per line, "
                 "for a farm queue or xargs -P) and wedges.csv");
    wedge->add_option("scene", wedgeScene, "The base scene file")->required();
    wedge->add_option("--vary", wedgeVary,
                      "key=v1,v2,...: a key path as the scene's messages name it (material.friction, "
                      "effects.colliders[0].response) and its values (JSON, or text); repeatable: every combination")
        ->required()
        ->check([](const std::string& v) {
            try {
                parseWedgeAxis(v);
            } catch (const std::exception& e) {
                return std::string(e.what());
            }
            return std::string();
        });
    wedge->add_option("-o,--output", wedgeOut, "Folder for wedge.NNNN.json, manifest.txt and wedges.csv (created)")
        ->required();
    wedge->add_option("--command", wedgeCommand, "The sdfcloth the manifest's lines run (default: sdfcloth, on PATH)");
    wedge->add_option("--simulate-flags", wedgeFlags, "Appended to every simulate line (e.g. \"--threads 4 -q\")");
    wedge->add_flag("--overwrite", wedgeOverwrite,
                    "Replace an earlier wedge in the folder: its scenes, manifest and CSV (not its runs' folders)");
    wedge->add_flag("-q,--quiet", wedgeQuiet, "No summary");
    try {
        app.parse(argc, argv);
        if (sim->parsed() && !o.resume.empty()) {
            if (!o.output.empty() || o.explain) throw CLI::ValidationError("--resume", "takes the output folder itself: leave out -o and --explain");
        } else if (sim->parsed()) {
            if (o.scene.empty()) throw CLI::RequiredError("scene");
            if (!o.explain && o.output.empty()) throw CLI::RequiredError("-o,--output (or --explain)");
        }
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? cli::kExitOk : cli::kExitUsage;
    }
    if (wedge->parsed()) {
        return cli::runTool("sdfcloth", 0, [&] {
            std::vector<WedgeAxis> axes;
            for (const std::string& v : wedgeVary) axes.push_back(parseWedgeAxis(v));
            const std::vector<Wedge> wedges = makeWedges(wedgeScene, axes, wedgeOut);
            const WedgeFiles f = writeWedges(wedges, axes, wedgeOut, wedgeCommand, wedgeFlags, wedgeOverwrite);
            if (!wedgeQuiet) {
                std::printf("sdfcloth wedge: %zu scenes in %s\n", f.scenes.size(), wedgeOut.c_str());
                std::printf("  manifest  %s (one simulate command per line)\n", f.manifest.c_str());
                std::printf("  values    %s\n", f.csv.c_str());
                std::printf("  run them  xargs -d '\\n' -P 2 -I{} sh -c '{}' < '%s'\n", f.manifest.c_str());
            }
            return cli::kExitOk;
        });
    }
    if (rob->parsed()) {
        for (int i = 0; i < argc; ++i) ro.commandLine += std::string(i ? " " : "") + (i ? argv[i] : "sdfcloth");
        return cli::runTool("sdfcloth", ro.threads, [&] { return cli::robustness(ro, checkOutputFolder); });
    }
    if (acc->parsed()) {
        for (int i = 0; i < argc; ++i) ao.commandLine += std::string(i ? " " : "") + (i ? argv[i] : "sdfcloth");
        return cli::runTool("sdfcloth", ao.threads, [&] { return cli::benchAccuracy(ao, checkOutputFolder); });
    }
    if (cmp->parsed()) {
        for (int i = 0; i < argc; ++i) co.commandLine += std::string(i ? " " : "") + (i ? argv[i] : "sdfcloth");
        const auto run = [&](const SceneDesc& scene, const std::string& out, cli::RunReport* report) {
            SimulateOptions ro;
            ro.scene = co.scene;
            ro.output = out;
            ro.quiet = true;
            ro.overwrite = true; // compare's own <response>/ runs: a rerun replaces them
            return runScene(ro, scene, std::chrono::steady_clock::now(), report);
        };
        return cli::runTool("sdfcloth", co.threads, [&] { return cli::compare(co, run, checkOutputFolder); });
    }
    return cli::runTool("sdfcloth", o.threads, [&] { return simulate(o); });
}
