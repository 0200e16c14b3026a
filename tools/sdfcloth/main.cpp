// sdfcloth: run a cloth scene (docs/scene-format.md) and write its frames.
//
//   sdfcloth simulate scene.json -o out/                 frames + metrics.csv into out/
//   sdfcloth simulate scene.json -o out/ --frames 50 --format ply --threads 4
//   sdfcloth simulate scene.json --explain               the solver's effect list, no run
//
// simulate writes out/frame.0000.<fmt> (the rest state), then every output.every-th frame
// (frame.0002, frame.0004, ... for every = 2) and the last frame, each atomically, and out/metrics.csv (one row per
// simulated frame, frame 0 included; rewritten every few frames so a crash leaves a complete
// file). out/ is created when missing; its parent must exist. --frames overrides the scene's
// "frames", --format its output.format. A progress bar with an ETA goes to stderr on a terminal.
// A frame with a NaN or infinite vertex stops the run before that frame is written.
// metrics.csv has each frame's contact counts and penetration depths (sim/metrics.h); when a
// collider dropped contacts because its max_contacts was reached, the run ends with one warning
// on stderr naming the collider(s).
//
// Exit codes: 0 ok, 1 bad input (unreadable or invalid scene, with the key path; a simulation
// that went non-finite; an output that cannot be written), 2 bad usage, 130 interrupted (Ctrl-C;
// the frames written so far and metrics.csv up to the last frame stay).
#include "cli_common.h"

#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/scene/scene.h>
#include <sdfcloth/sim/build.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>
#include <sdfcloth/version.h>

#include <CLI/CLI.hpp>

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
};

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

/// One warning for every collider that dropped contacts (max_contacts reached) during the run.
void warnContactOverflow(const Simulation& sim)
{
    std::string which;
    for (std::size_t i = 0; i < sim.colliders.size(); ++i) {
        const ColliderEffect* c = sim.colliders[i];
        const std::size_t dropped = c ? c->stats().overflowTotal : 0;
        if (dropped == 0) continue;
        which += std::string(which.empty() ? "" : "; ") + "effects.colliders[" + std::to_string(i) + "] ('" +
                 c->settings().label + "', max_contacts " + std::to_string(c->settings().maxContacts) + "): " +
                 std::to_string(dropped) + " contact" + (dropped == 1 ? "" : "s") + " dropped";
    }
    if (which.empty()) return;
    std::fprintf(stderr,
                 "sdfcloth: warning: contact buffer full: %s over the run; the dropped contacts had no response. "
                 "Raise max_contacts in the scene (0: no limit).\n",
                 which.c_str());
}

int simulate(const SimulateOptions& o)
{
    const auto tStart = std::chrono::steady_clock::now();
    if (!o.explain) checkOutputFolder(o.output); // before a long load; nothing is created yet

    SceneDesc scene = loadScene(o.scene);
    if (o.frames > 0) scene.frames = o.frames;
    if (o.format == "obj") scene.output.format = OutputFormat::Obj;
    else if (o.format == "ply") scene.output.format = OutputFormat::Ply;

    Simulation sim = buildSimulation(scene);
    if (!sim.solver) throw ValueError(o.scene + ": the scene built no solver");
    if (o.explain) {
        std::printf("%s", sim.solver->explain().c_str());
        return cli::kExitOk;
    }

    const ClothModel& model = sim.solver->model();
    const std::vector<Tri>& triangles = model.rest.triangles;
    const Vec3f gravity = scene.effects.gravity ? scene.effects.gravity->accelerationMPerS2 : Vec3f{};
    const int frames = scene.frames;
    const int every = std::max(1, scene.output.every);
    const OutputFormat format = scene.output.format;

    if (cli::interrupted()) throw InterruptedError("while loading the scene");
    std::error_code ec;
    fs::create_directory(o.output, ec);
    if (ec && !fs::is_directory(o.output)) {
        throw IoError(o.output + ": cannot create the output folder: " + ec.message());
    }

    MetricsCsvWriter csv((fs::path(o.output) / "metrics.csv").string(), 20);
    cli::ProgressBar bar("sdfcloth", !o.quiet);
    const ProgressCallback progress = bar.callback();

    int written = 0;
    const auto writeFrameFile = [&](int k) {
        writeFrame(frameFileName(o.output, k, format), format, sim.state.x, triangles);
        ++written;
    };

    FrameMetrics m0 = measureFrame(model, sim.state, gravity);
    addContactMetrics(m0, sim.colliders); // no detection yet: zeros
    m0.frame = 0;
    if (m0.nonFinite) {
        csv.add(m0);
        csv.flush();
        throw ValueError(o.scene + ": frame 0: vertex " + std::to_string(m0.firstBadVertex) +
                         " is not finite (NaN or inf); stopping before writing it");
    }
    csv.add(m0);
    writeFrameFile(0);

    const auto tSim = std::chrono::steady_clock::now();
    const int digits = int(std::to_string(frames).size());
    double stepTotal = 0.0;
    int simulated = 0;
    FrameMetrics last = m0;
    for (int k = 1; k <= frames; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        sim.solver->step(sim.state, sim.frameDt);
        const double stepSeconds = secondsSince(t0);
        stepTotal += stepSeconds;
        simulated = k;

        FrameMetrics m = measureFrame(model, sim.state, gravity);
        addContactMetrics(m, sim.colliders);
        m.frame = k;
        m.stepSeconds = stepSeconds;
        csv.add(m);
        last = m;
        if (m.nonFinite) {
            bar.finish();
            csv.flush();
            throw ValueError(o.scene + ": frame " + std::to_string(k) + ": vertex " +
                             std::to_string(m.firstBadVertex) +
                             " is not finite (NaN or inf); stopping before writing it");
        }
        // Every n-th frame, and always the last: a run's final state is what users look at.
        if (k % every == 0 || k == frames) writeFrameFile(k);

        const double elapsed = secondsSince(tSim);
        char stage[96];
        // Fixed width, so a shorter stage never leaves characters of the last one behind.
        std::snprintf(stage, sizeof stage, "frame %*d/%d, ETA %-6s", digits, k, frames,
                      formatDuration(elapsed / k * (frames - k)).c_str());
        if (!progress(stage, float(k) / float(frames))) {
            bar.finish();
            csv.flush();
            warnContactOverflow(sim);
            std::fprintf(stderr,
                         "sdfcloth: interrupted at frame %d/%d; %d frame file%s and metrics.csv up to frame %d "
                         "are in %s\n",
                         k, frames, written, written == 1 ? "" : "s", k, o.output.c_str());
            return cli::kExitInterrupted;
        }
    }
    csv.flush();
    bar.finish();
    warnContactOverflow(sim);
    if (o.quiet) return cli::kExitOk;

    const double wall = secondsSince(tStart);
    std::printf("sdfcloth %s: %s -> %s\n", SDFCLOTH_VERSION_STRING, o.scene.c_str(), o.output.c_str());
    std::printf("  cloth     %zu vertices, %zu triangles, %zu effects\n", model.vertexCount(), triangles.size(),
                sim.solver->effects().size());
    std::printf("  frames    %d simulated (%.4g s at %g Hz, %d substeps), %d written as %s (every %d) + metrics.csv\n",
                simulated, simulated * double(sim.frameDt), scene.frameRateHz, scene.substeps, written,
                toString(format), every);
    if (!sim.colliders.empty()) {
        std::printf("  contacts  %zu collider%s; last frame %zu contacts (%zu vertex, %zu edge, %zu face), max "
                    "penetration %.3g m, mean %.3g m\n",
                    sim.colliders.size(), sim.colliders.size() == 1 ? "" : "s", last.contacts, last.vertexContacts, last.edgeContacts, last.faceContacts,
                    double(last.maxPenetration), double(last.meanPenetration));
    }
    std::printf("  time      wall %.2f s, stepping %.2f s, %.2f ms/frame\n", wall, stepTotal,
                simulated ? 1e3 * stepTotal / simulated : 0.0);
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
    sim->add_option("scene", o.scene, "Scene file (JSON, docs/scene-format.md)")->required();
    sim->add_option("-o,--output", o.output, "Output folder (created if missing; its parent must exist)");
    sim->add_option("--frames", o.frames, "Frames to simulate (default: the scene's \"frames\")")
        ->check(CLI::PositiveNumber);
    sim->add_option("--format", o.format, "Frame file format (default: the scene's output.format)")
        ->check(CLI::IsMember({"obj", "ply"}));
    sim->add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
    sim->add_flag("-q,--quiet", o.quiet, "No progress bar, no summary");
    sim->add_flag("--explain", o.explain, "Print the solver's effect list with parameters, then exit");
    try {
        app.parse(argc, argv);
        if (!o.explain && o.output.empty()) throw CLI::RequiredError("-o,--output (or --explain)");
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? cli::kExitOk : cli::kExitUsage;
    }
    return cli::runTool("sdfcloth", o.threads, [&] { return simulate(o); });
}
