#include <sdfcloth/run/run_folder.h>

#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <utility>

namespace fs = std::filesystem;

namespace sdfcloth {

namespace {

/// metrics.csv (and jitter.csv) are rewritten every this many rows between checkpoints.
constexpr int kCsvEvery = 20;

/// Temp files of atomic writes (util/atomic_file.cpp: ".<name>.<8 hex>.tmp").
bool isTempFile(const std::string& name)
{
    static const std::regex temp(R"(\..+\.[0-9a-f]{8}\.tmp)");
    return std::regex_match(name, temp);
}

/// A file a run writes (RunFolder::runFiles).
bool isRunFile(const std::string& name)
{
    static const std::regex frame(R"(frame\.[0-9]{4,}\.(obj|ply))");
    return name == "metrics.csv" || name == "jitter.csv" || name == "checkpoint.bin" || std::regex_match(name, frame) ||
           isTempFile(name);
}

} // namespace

std::vector<std::string> RunFolder::runFiles(const std::string& dir)
{
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file(ec) && isRunFile(name)) names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
}

void RunFolder::removeRun(const std::string& dir)
{
    for (const std::string& name : runFiles(dir)) {
        const fs::path p = fs::path(dir) / name;
        std::error_code ec;
        fs::remove(p, ec);
        if (ec) throw IoError(p.string() + ": cannot remove the earlier run's file: " + ec.message());
    }
}

std::string RunFolder::framePath(const std::string& dir, const SceneDesc& scene, int runFrame)
{
    return frameFileName(dir, scene.output.startFrame + runFrame, scene.output.format);
}

std::string RunFolder::checkpointPath(const std::string& dir) { return (fs::path(dir) / "checkpoint.bin").string(); }

RunFolder::RunFolder(Run& run, std::string dir, std::optional<Origin> origin, int)
    : mRun(run), mDir(std::move(dir)), mOrigin(std::move(origin)), mCsv((fs::path(mDir) / "metrics.csv").string(), kCsvEvery),
      mJitterPath((fs::path(mDir) / "jitter.csv").string())
{
}

RunFolder::RunFolder(Run& run, std::string dir, std::optional<Origin> origin)
    : RunFolder(run, std::move(dir), std::move(origin), 0)
{
    std::error_code ec;
    fs::create_directory(mDir, ec);
    if (ec && !fs::is_directory(mDir)) throw IoError(mDir + ": cannot create the output folder: " + ec.message());
    mFirst = mRun.frame();
    mCsv.add(mRun.last());
    if (mRun.last().nonFinite) {
        flush();
        mRun.throwIfNotFinite();
    }
    writeFrameFile();
    writeCheckpointNow();
}

RunFolder::RunFolder(Run& run, std::string dir, Origin origin, const Checkpoint& from)
    : RunFolder(run, std::move(dir), std::move(origin), 0)
{
    const std::string what = checkpointPath(mDir);
    mRun.restoreFrom(from, what);
    mCsv.restore(from.metricsCsv, std::size_t(from.metricsRows));
    mWritten = from.framesWritten;
    mFirst = from.frame;
    mCheckpointed = from.frame;
    // Temp files of atomic writes a kill left.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(mDir, ec)) {
        if (e.is_regular_file(ec) && isTempFile(e.path().filename().string())) fs::remove(e.path(), ec);
    }
    // A finished run wrote its last frame even off the output.every grid; extended, it is a
    // longer run, which writes no file there: that one goes, so the folder is the longer run's.
    const int every = std::max(1, mRun.scene().output.every);
    if (from.frame == from.frames && mRun.scene().frames > from.frames && from.frame % every != 0) {
        if (fs::remove(framePath(mDir, mRun.scene(), from.frame), ec)) --mWritten;
    }
}

void RunFolder::writeFrameFile()
{
    const ClothState& state = mRun.simulation().state;
    writeFrame(framePath(mDir, mRun.scene(), mRun.frame()), mRun.scene().output.format, state.x,
               mRun.model().rest.triangles, &state.v);
    ++mWritten;
}

void RunFolder::flush()
{
    mCsv.flush();
    if (mRun.jitter()) mRun.jitter()->writeCsv(mJitterPath);
}

void RunFolder::writeCheckpointNow()
{
    if (!mOrigin) return;
    // metrics.csv and jitter.csv first: on disk they always reach at least the checkpoint's frame.
    flush();
    Checkpoint c;
    c.scenePath = mOrigin->scenePath;
    c.key = mOrigin->key;
    c.frames = mRun.scene().frames;
    mRun.saveTo(c);
    c.framesWritten = mWritten;
    c.metricsCsv = mCsv.text();
    c.metricsRows = mCsv.rows();
    writeCheckpoint(checkpointPath(mDir), c);
    mCheckpointed = mRun.frame();
}

void RunFolder::record()
{
    const int k = mRun.frame();
    const int frames = mRun.scene().frames;
    mCsv.add(mRun.last());
    if (mRun.jitter() && k % kCsvEvery == 0) mRun.jitter()->writeCsv(mJitterPath);
    if (mRun.last().nonFinite) {
        flush();
        mRun.throwIfNotFinite();
    }
    // Every n-th frame, and always the last: a run's final state is what users look at.
    const int every = std::max(1, mRun.scene().output.every);
    if (k % every == 0 || k == frames) writeFrameFile();
    const int checkpointEvery = std::max(0, mRun.scene().output.checkpointEvery);
    if (k == frames || (checkpointEvery > 0 && k % checkpointEvery == 0)) writeCheckpointNow();
}

void RunFolder::interrupt()
{
    flush();
    if (mCheckpointed != mRun.frame()) writeCheckpointNow();
}

void RunFolder::finish() { flush(); }

bool runToEnd(Run& run, RunFolder& folder, const ProgressCallback& progress)
{
    const int frames = run.scene().frames;
    while (run.frame() < frames) {
        run.step();
        folder.record();
        const int k = run.frame();
        if (progress && !progress("frame " + std::to_string(k) + "/" + std::to_string(frames), float(k) / float(frames))) {
            folder.interrupt();
            return false;
        }
    }
    folder.finish();
    return true;
}

} // namespace sdfcloth
