// RunFolder: a Run written into an output folder as `sdfcloth simulate` writes one, and the
// frame loop that fills it (docs/scene-format.md, "output"):
//   frame.####.<obj|ply>  frame 0, every output.every-th frame and the last (io/frame_writer.h)
//   metrics.csv           one row per frame, frame 0 included (sim/metrics.h), rewritten every
//                         20 rows and at every checkpoint
//   jitter.csv            where the scene names metrics.jitter (sim/jitter.h), likewise
//   checkpoint.bin        frame 0, every output.checkpoint_every-th frame, on interrupt and at
//                         the end, after metrics.csv and jitter.csv (run/checkpoint.h)
// Every file is written atomically: a kill leaves the last complete version of each. A resumed
// run writes the frames, metrics.csv (but its wall-clock step_seconds) and jitter.csv of an
// uninterrupted one, bitwise.
#pragma once

#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/progress.h>

#include <optional>
#include <string>
#include <vector>

namespace sdfcloth {

class RunFolder {
public:
    /// What a checkpoint records of where the run came from (see Checkpoint).
    struct Origin {
        std::string scenePath; ///< the scene file, absolute
        CheckpointKey key;
    };

    /// Starts `run`, at frame 0, into `dir`: creates the folder (IoError when it cannot: its
    /// parent must exist), then writes frame 0's metrics row, frame file and checkpoint (no
    /// checkpoints without an origin). When frame 0 is not finite, metrics.csv is written and
    /// Run::throwIfNotFinite's ValueError thrown instead. `run` must outlive the folder.
    RunFolder(Run& run, std::string dir, std::optional<Origin> origin);

    /// Continues a run in `dir` from its checkpoint `from` (read from dir/checkpoint.bin and
    /// checked against `origin` by the caller): restores `run` (Run::restoreFrom) and the
    /// metrics rows, and removes the temp files of writes a kill interrupted. `run`'s scene may
    /// end later than the checkpoint's run (it is extended): a finished run's last frame file,
    /// written off the output.every grid, is then removed, as the longer run writes none there.
    RunFolder(Run& run, std::string dir, Origin origin, const Checkpoint& from);

    /// Records the frame `run` has just stepped to: its metrics row, jitter.csv every 20th
    /// frame, the frame file and the checkpoint when they are due. A non-finite frame is not
    /// written: metrics.csv and jitter.csv are, then Run::throwIfNotFinite's ValueError thrown.
    void record();
    /// The run stops early: metrics.csv and jitter.csv written, and a checkpoint of this frame
    /// if it has none yet.
    void interrupt();
    /// The run is over: metrics.csv and jitter.csv written.
    void finish();

    const std::string& dir() const { return mDir; }
    /// Frame files written so far, by this run and the one it resumes.
    int framesWritten() const { return mWritten; }
    /// The frame the folder started from: 0, or the resumed checkpoint's.
    int firstFrame() const { return mFirst; }

    /// The frame file of run frame `runFrame` of `scene` in `dir`: numbered from
    /// output.start_frame, in output.format (frameFileName).
    static std::string framePath(const std::string& dir, const SceneDesc& scene, int runFrame);
    /// The path of checkpoint.bin in `dir`.
    static std::string checkpointPath(const std::string& dir);
    /// The files a run wrote in `dir` (frame.<digits>.obj|ply, metrics.csv, jitter.csv,
    /// checkpoint.bin, and the temp files of writes a kill interrupted), file names sorted;
    /// empty when it holds none or does not exist. A new run into a folder that holds some
    /// would mix its files with the old run's (an old run's later frames stay beside the new
    /// ones), so `sdfcloth simulate` refuses such a folder unless told to replace the run.
    static std::vector<std::string> runFiles(const std::string& dir);
    /// Removes runFiles(dir) and nothing else. Throws IoError naming a file it cannot remove.
    static void removeRun(const std::string& dir);

private:
    /// The members both public constructors start from (the int only tells it apart).
    RunFolder(Run& run, std::string dir, std::optional<Origin> origin, int);
    void writeFrameFile();
    void flush();
    void writeCheckpointNow();

    Run& mRun;
    std::string mDir;
    std::optional<Origin> mOrigin;
    MetricsCsvWriter mCsv;
    std::string mJitterPath;
    int mWritten = 0;
    int mFirst = 0;
    int mCheckpointed = -1; ///< the frame of the last checkpoint written
};

/// Steps `run` to its scene's last frame, recording each frame in `folder`. After each frame
/// progress("frame k/N", k / N) is asked to go on; false stops the run (folder.interrupt())
/// and returns false. True when the last frame is reached (folder.finish() done).
bool runToEnd(Run& run, RunFolder& folder, const ProgressCallback& progress);

} // namespace sdfcloth
