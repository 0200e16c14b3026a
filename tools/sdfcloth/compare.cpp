#include "compare.h"

#include "cli_common.h"
#include "report_util.h"

#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace sdfcloth::cli {

namespace {

struct Row {
    ContactResponse response;
    JitterSummary jitter;
    double msPerFrame = 0.0;
};

/// a / b as "1234x"; "inf" when b is 0 and a is not, "-" when both are 0.
std::string ratio(double a, double b)
{
    if (b > 0.0) {
        char buf[32];
        const double r = a / b;
        std::snprintf(buf, sizeof buf, r >= 100.0 ? "%.0fx" : "%.3fx", r);
        return buf;
    }
    return a > 0.0 ? "inf" : "-";
}

const Row* find(const std::vector<Row>& rows, ContactResponse r)
{
    for (const Row& row : rows)
        if (row.response == r) return &row;
    return nullptr;
}

} // namespace

std::vector<ContactResponse> parseResponses(const std::string& list)
{
    std::vector<ContactResponse> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
        ContactResponse r;
        if (item == "pbd") r = ContactResponse::Pbd;
        else if (item == "velocity") r = ContactResponse::Velocity;
        else if (item == "split") r = ContactResponse::Split;
        else throw ValueError("--responses: unknown response '" + item + "' (pbd, velocity, split)");
        for (ContactResponse seen : out)
            if (seen == r) throw ValueError("--responses: '" + item + "' is named twice");
        out.push_back(r);
    }
    if (out.empty()) throw ValueError("--responses: names no response (pbd, velocity, split)");
    return out;
}

std::string jitterLine(const JitterSummary& s) { return s.describe(); }

int compare(const CompareOptions& o, const RunSceneFn& run, const std::function<void(const std::string&)>& checkOutput)
{
    const std::vector<ContactResponse> responses = parseResponses(o.responses);
    checkOutput(o.output);
    SceneDesc scene = loadScene(o.scene);
    if (o.frames > 0) scene.frames = o.frames;
    if (scene.effects.colliders.empty()) {
        throw ValueError(o.scene + ": effects.colliders: compare needs a collider (the responses are theirs)");
    }
    if (!scene.metrics.jitter) {
        throw ValueError(o.scene + ": metrics.jitter: compare needs this block (which collider and vertex to measure; "
                                   "docs/scene-format.md)");
    }

    std::error_code ec;
    fs::create_directory(o.output, ec);
    if (ec && !fs::is_directory(o.output)) {
        throw IoError(o.output + ": cannot create the output folder: " + ec.message());
    }

    std::vector<Row> rows;
    for (ContactResponse r : responses) {
        SceneDesc s = scene;
        for (ColliderDesc& c : s.effects.colliders) c.settings.response = r;
        const std::string out = (fs::path(o.output) / toString(r)).string();
        if (!o.quiet) {
            std::fprintf(stderr, "sdfcloth compare: %s: %d frames -> %s\n", toString(r), s.frames, out.c_str());
        }
        RunReport report;
        const int code = run(s, out, &report);
        if (code != kExitOk) return code;
        if (!report.jitter) throw ValueError(o.scene + ": the run measured no jitter");
        rows.push_back({r, *report.jitter, report.simulated ? 1e3 * report.stepSeconds / report.simulated : 0.0});
    }

    // The table: terminal, compare.csv, compare.md.
    const JitterMetricDesc& jd = *scene.metrics.jitter;
    std::string csv =
        "response,steps,mean_contact_vertices,rms_normal_motion_m,peak_normal_motion_m,rms_phi_second_diff_m,"
        "max_penetration_m,mean_tangential_motion_m,ms_per_frame\n";
    char line[512];
    std::string text;
    std::snprintf(line, sizeof line, "%-9s %10s %10s %10s %10s %10s %9s\n", "response", "rms_n (m)", "peak_n (m)",
                  "rms_d2phi", "max_pen", "tangent", "ms/frame");
    text += line;
    std::string md = "| response | RMS normal motion (m) | peak normal motion (m) | RMS phi 2nd difference (m) | "
                     "max penetration (m) | mean tangential motion (m/step) | ms/frame |\n"
                     "|---|---|---|---|---|---|---|\n";
    for (const Row& row : rows) {
        const JitterSummary& j = row.jitter;
        std::snprintf(line, sizeof line, "%s,%zu,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n", toString(row.response), j.steps,
                      j.meanContactVertices, j.rmsNormalMotionM, j.peakNormalMotionM, j.rmsPhiSecondDiffM,
                      double(j.maxPenetrationM), j.meanTangentialMotionM, row.msPerFrame);
        csv += line;
        std::snprintf(line, sizeof line, "%-9s %10s %10s %10s %10s %10s %9.2f\n", toString(row.response),
                      sci(j.rmsNormalMotionM).c_str(), sci(j.peakNormalMotionM).c_str(),
                      sci(j.rmsPhiSecondDiffM).c_str(), sci(j.maxPenetrationM).c_str(),
                      sci(j.meanTangentialMotionM).c_str(), row.msPerFrame);
        text += line;
        std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %s | %s | %.2f |\n", toString(row.response),
                      sci(j.rmsNormalMotionM).c_str(), sci(j.peakNormalMotionM).c_str(),
                      sci(j.rmsPhiSecondDiffM).c_str(), sci(j.maxPenetrationM).c_str(),
                      sci(j.meanTangentialMotionM).c_str(), row.msPerFrame);
        md += line;
    }
    std::string ratios;
    const Row* split = find(rows, ContactResponse::Split);
    for (ContactResponse base : {ContactResponse::Velocity, ContactResponse::Pbd}) {
        const Row* b = find(rows, base);
        if (!b || !split) continue;
        std::snprintf(line, sizeof line, "%s/split: normal motion RMS %s, peak %s, phi 2nd difference RMS %s, "
                                         "tangential motion %s\n",
                      toString(base), ratio(b->jitter.rmsNormalMotionM, split->jitter.rmsNormalMotionM).c_str(),
                      ratio(b->jitter.peakNormalMotionM, split->jitter.peakNormalMotionM).c_str(),
                      ratio(b->jitter.rmsPhiSecondDiffM, split->jitter.rmsPhiSecondDiffM).c_str(),
                      ratio(b->jitter.meanTangentialMotionM, split->jitter.meanTangentialMotionM).c_str());
        ratios += line;
    }
    const JitterSummary& first = rows.front().jitter;
    if (first.steps == 0) {
        std::fprintf(stderr, "sdfcloth compare: warning: the window is empty (metrics.jitter.start %g s is after the "
                             "last frame at %g s): every measure is 0\n",
                     jd.startS, scene.durationS());
    }
    std::snprintf(line, sizeof line,
                  "window: %zu steps from %.3g s; contact: phi < %.3g m at collider %zu; traced vertex %u\n",
                  first.steps, jd.startS, first.contactThresholdM, jd.collider, unsigned(jd.vertex));
    const std::string window = line;

    md = "# sdfcloth compare: " + o.scene + "\n\n" + (o.commandLine.empty() ? "" : "`" + o.commandLine + "`\n\n") +
         window + "\n" + md + "\n";
    if (!ratios.empty()) {
        std::string r = ratios;
        md += "Ratios (baseline / split):\n\n";
        std::stringstream rs(ratios);
        std::string l;
        while (std::getline(rs, l)) md += "- " + l + "\n";
    }
    writeFileAtomically((fs::path(o.output) / "compare.csv").string(), csv);
    writeFileAtomically((fs::path(o.output) / "compare.md").string(), md);

    // The picture.
    const std::string png = (fs::path(o.output) / "compare.png").string();
    std::string responsesArg;
    for (const Row& row : rows) responsesArg += std::string(responsesArg.empty() ? "" : ",") + toString(row.response);
    char start[32];
    std::snprintf(start, sizeof start, "%.9g", jd.startS);
    const std::string pictureNote =
        drawWithPython("plot_compare.py",
                       {o.output, "--responses", responsesArg, "-o", png, "--start", start, "--title",
                        fs::path(o.scene).filename().string()},
                       "compare.png");
    if (!pictureNote.empty()) fs::remove(png, ec);
    if (!pictureNote.empty()) std::fprintf(stderr, "sdfcloth compare: %s\n", pictureNote.c_str());

    if (!o.quiet) {
        std::printf("sdfcloth compare: %s -> %s\n  %s%s%s", o.scene.c_str(), o.output.c_str(), window.c_str(),
                    text.c_str(), ratios.c_str());
        std::printf("  wrote %s, %s%s\n", (fs::path(o.output) / "compare.csv").string().c_str(),
                    (fs::path(o.output) / "compare.md").string().c_str(),
                    pictureNote.empty() ? (", " + png).c_str() : "");
    }
    return kExitOk;
}

} // namespace sdfcloth::cli
