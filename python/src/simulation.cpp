// Simulation: a scene's Run (run/run.h), stepped frame by frame as `sdfcloth simulate` steps it
// (the same Run, the same frame writer), so the frames it writes are bitwise the CLI's.
#include "bindings.h"
#include "grid_object.h"
#include "scene_object.h"

#include <sdfcloth/io/frame_writer.h>
#include <sdfcloth/run/checkpoint.h>
#include <sdfcloth/run/resume.h>
#include <sdfcloth/run/run.h>
#include <sdfcloth/run/run_folder.h>
#include <sdfcloth/scene/build.h>
#include <sdfcloth/sim/jitter.h>
#include <sdfcloth/sim/metrics.h>
#include <sdfcloth/util/errors.h>

#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <array>
#include <exception>
#include <filesystem>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

namespace sdfcloth::python {

namespace {

class PySimulation {
public:
    PySimulation(const PyScene& scene, int threads) : mScene(scene.desc), mThreads(threads)
    {
        mFilePath = scene.filePath;
        mFileFrames = scene.fileFrames;
        mFileFormat = scene.fileFormat;
        if (threads < 0) throw sdfcloth::ValueError("Simulation: threads: must be >= 0 (0: all cores)");
        {
            py::gil_scoped_release nogil;
            auto limit = threadLimit();
            mRun = std::make_unique<Run>(mScene);
            mMetrics.push_back(mRun->last());
        }
        mRun->throwIfNotFinite();
    }

    /// One frame step (scene.frame_dt in scene.substeps substeps), GIL released.
    void step()
    {
        {
            py::gil_scoped_release nogil;
            auto limit = threadLimit();
            mMetrics.push_back(mRun->step());
        }
        mRun->throwIfNotFinite();
    }

    /// `frames` steps (default: up to the scene's frame count); callback(sim) after each, False
    /// stops. With `output`, into a run folder as `sdfcloth simulate -o` writes one (RunFolder).
    int run(std::optional<int> frames, py::object callback, py::object self, py::object output, bool overwrite)
    {
        const int n = frames ? *frames : std::max(0, mScene.frames - frame());
        if (n < 0) throw sdfcloth::ValueError("Simulation.run: frames: must be >= 0");
        std::optional<RunFolder> folder;
        if (!output.is_none()) {
            const std::string dir = fspath(output);
            if (frame() != 0)
                throw sdfcloth::ValueError("Simulation.run: output: a run folder starts at frame 0; this simulation is at frame " +
                                           std::to_string(frame()));
            if (n > mScene.frames - frame())
                throw sdfcloth::ValueError("Simulation.run: frames: " + std::to_string(n) + " steps past the scene's last frame (" +
                                           std::to_string(mScene.frames) + "): a run folder ends there; set scene.frames for a longer run");
            const std::vector<std::string> old = RunFolder::runFiles(dir);
            if (!old.empty() && !overwrite)
                throw sdfcloth::IoError(dir + ": holds an earlier run (" + old.front() +
                                        ", ...): overwrite=True replaces it (removing that run's files only)");
            py::gil_scoped_release nogil;
            std::optional<RunFolder::Origin> origin;
            if (!mFilePath.empty()) {
                // What `sdfcloth simulate` records for this scene file with these overrides.
                origin.emplace();
                origin->scenePath = std::filesystem::absolute(mFilePath).lexically_normal().string();
                origin->key = makeCheckpointKey(
                    mFilePath, mScene,
                    runOverrides(mScene.frames != mFileFrames ? mScene.frames : 0,
                                 mScene.output.format != mFileFormat ? toString(mScene.output.format) : "", ""));
            }
            if (!old.empty()) RunFolder::removeRun(dir);
            folder.emplace(*mRun, dir, origin);
        }
        int done = 0;
        // Python's own checks after each frame: Ctrl-C, then callback(sim); false stops.
        const auto pythonSaysStop = [&]() -> bool {
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
            if (callback.is_none()) return false;
            py::object r = callback(self);
            return !r.is_none() && !py::bool_(r);
        };
        if (!folder) {
            for (int k = 0; k < n; ++k) {
                step();
                ++done;
                if (pythonSaysStop()) break;
            }
            return done;
        }
        // The CLI's frame loop (runToEnd): the folder records each frame, refuses one that is
        // not finite (no frame file or checkpoint of it), checkpoints the last frame when the
        // run stops early and finishes it at scene.frames. An error of Python's own stops it
        // as an interruption, then is raised again.
        std::exception_ptr pythonError;
        {
            py::gil_scoped_release nogil;
            auto limit = threadLimit();
            runToEnd(*mRun, *folder, [&](std::string_view, float) {
                mMetrics.push_back(mRun->last());
                ++done;
                py::gil_scoped_acquire gil;
                try {
                    if (pythonSaysStop()) return false;
                } catch (...) {
                    pythonError = std::current_exception();
                    return false;
                }
                return done < n || frame() >= mScene.frames;
            });
        }
        if (pythonError) std::rethrow_exception(pythonError);
        return done;
    }

    void writeFrame(py::object pathLike, std::optional<std::string> format) const
    {
        const std::string path = fspath(pathLike);
        OutputFormat f = mScene.output.format;
        if (format) {
            if (*format == "obj") f = OutputFormat::Obj;
            else if (*format == "ply") f = OutputFormat::Ply;
            else throw sdfcloth::ValueError("write_frame: format: must be \"obj\" or \"ply\", got \"" + *format + "\"");
        }
        py::gil_scoped_release nogil;
        sdfcloth::writeFrame(path, f, state().x, model().rest.triangles, &state().v);
    }

    py::dict metrics() const
    {
        const std::size_t n = mMetrics.size();
        py::array_t<std::int64_t> frame(n), nonFinite(n), badVertex(n), contacts(n), vertexC(n), edgeC(n), faceC(n),
            culled(n), overflow(n);
        py::array_t<double> time(n), stepS(n), ke(n), pe(n);
        py::array_t<float> maxSpeed(n), maxPen(n), meanPen(n);
        for (std::size_t i = 0; i < n; ++i) {
            const FrameMetrics& m = mMetrics[i];
            frame.mutable_at(i) = m.frame;
            time.mutable_at(i) = m.time;
            stepS.mutable_at(i) = m.stepSeconds;
            ke.mutable_at(i) = m.kineticEnergy;
            pe.mutable_at(i) = m.potentialEnergy;
            maxSpeed.mutable_at(i) = m.maxSpeed;
            nonFinite.mutable_at(i) = std::int64_t(m.nonFinite);
            badVertex.mutable_at(i) = m.firstBadVertex == kNoBadVertex ? -1 : std::int64_t(m.firstBadVertex);
            contacts.mutable_at(i) = std::int64_t(m.contacts);
            vertexC.mutable_at(i) = std::int64_t(m.vertexContacts);
            edgeC.mutable_at(i) = std::int64_t(m.edgeContacts);
            faceC.mutable_at(i) = std::int64_t(m.faceContacts);
            culled.mutable_at(i) = std::int64_t(m.culled);
            maxPen.mutable_at(i) = m.maxPenetration;
            meanPen.mutable_at(i) = m.meanPenetration;
            overflow.mutable_at(i) = std::int64_t(m.contactOverflow);
        }
        py::dict d;
        d["frame"] = frame;
        d["time_s"] = time;
        d["step_seconds"] = stepS;
        d["kinetic_energy_j"] = ke;
        d["potential_energy_j"] = pe;
        d["max_speed_m_per_s"] = maxSpeed;
        d["non_finite"] = nonFinite;
        d["first_bad_vertex"] = badVertex;
        d["contacts"] = contacts;
        d["vertex_contacts"] = vertexC;
        d["edge_contacts"] = edgeC;
        d["face_contacts"] = faceC;
        d["culled"] = culled;
        d["max_penetration_m"] = maxPen;
        d["mean_penetration_m"] = meanPen;
        d["contact_overflow"] = overflow;
        return d;
    }

    std::string metricsCsv() const
    {
        MetricsCsvWriter w("", 0);
        for (const FrameMetrics& m : mMetrics) w.add(m);
        return w.text();
    }

    py::object jitter() const
    {
        const JitterMeter* jitter = mRun->jitter();
        if (!jitter) return py::none();
        const auto& steps = jitter->steps();
        const std::size_t n = steps.size();
        const double nan = std::numeric_limits<double>::quiet_NaN();
        py::array_t<std::int64_t> frame(n), contactV(n);
        py::array_t<double> time(n), rms(n), peak(n), second(n), tangential(n), tracePhi(n), maxPen(n);
        py::array_t<double> tracePos({n, std::size_t(3)});
        for (std::size_t i = 0; i < n; ++i) {
            const JitterStep& s = steps[i];
            frame.mutable_at(i) = s.frame;
            time.mutable_at(i) = s.timeS;
            contactV.mutable_at(i) = std::int64_t(s.contactVertices);
            rms.mutable_at(i) = s.motionSamples ? s.rmsNormalMotionM : nan;
            peak.mutable_at(i) = s.motionSamples ? s.peakNormalMotionM : nan;
            tangential.mutable_at(i) = s.motionSamples ? s.meanTangentialMotionM : nan;
            second.mutable_at(i) = s.secondDiffSamples ? s.rmsPhiSecondDiffM : nan;
            tracePhi.mutable_at(i) = s.hasTrace ? double(s.tracePhiM) : nan;
            for (int k = 0; k < 3; ++k) tracePos.mutable_at(i, k) = s.hasTrace ? double(s.tracePositionM[k]) : nan;
            maxPen.mutable_at(i) = s.maxPenetrationM;
        }
        py::dict d;
        d["frame"] = frame;
        d["time_s"] = time;
        d["contact_vertices"] = contactV;
        d["rms_normal_motion_m"] = rms;
        d["peak_normal_motion_m"] = peak;
        d["rms_phi_second_diff_m"] = second;
        d["mean_tangential_motion_m"] = tangential;
        d["trace_phi_m"] = tracePhi;
        d["trace_position_m"] = tracePos;
        d["max_penetration_m"] = maxPen;
        const JitterSummary& su = jitter->summary();
        py::dict s;
        s["steps"] = su.steps;
        s["start_s"] = su.startTimeS;
        s["contact_threshold_m"] = su.contactThresholdM;
        s["mean_contact_vertices"] = su.meanContactVertices;
        s["rms_normal_motion_m"] = su.rmsNormalMotionM;
        s["peak_normal_motion_m"] = su.peakNormalMotionM;
        s["mean_tangential_motion_m"] = su.meanTangentialMotionM;
        s["rms_phi_second_diff_m"] = su.rmsPhiSecondDiffM;
        s["max_penetration_m"] = su.maxPenetrationM;
        s["describe"] = su.describe();
        d["summary"] = s;
        return std::move(d);
    }

    const ClothModel& model() const { return mRun->model(); }
    const ClothState& state() const { return mRun->simulation().state; }
    ClothState& state() { return mRun->simulation().state; }
    int frame() const { return mRun->frame(); }
    const SceneDesc& scene() const { return mScene; }
    // A Scene.from_file's path, frames and format (PyScene): its run folders checkpoint.
    std::string mFilePath;
    int mFileFrames = 0;
    OutputFormat mFileFormat = OutputFormat::Obj;
    Run& run() { return *mRun; }
    std::string explain() const { return mRun->simulation().solver->explain(); }

private:
    std::unique_ptr<tbb::global_control> threadLimit() const
    {
        if (mThreads <= 0) return nullptr;
        return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                     std::size_t(mThreads));
    }
    SceneDesc mScene;
    int mThreads = 0;
    std::unique_ptr<Run> mRun; // the CLI's step: the same build, step, metrics and jitter meter
    std::vector<FrameMetrics> mMetrics;
};

/// Copies an (N, 3) array into a state vector of the same size.
void assignVec3(std::vector<Vec3f>& dst, const py::object& src, const char* what)
{
    PointArray a = PointArray::ensure(src);
    if (!a) throw py::error_already_set();
    const std::size_t n = checkNx3(a, what);
    if (n != dst.size()) {
        throw sdfcloth::ValueError(std::string(what) + ": expected " + std::to_string(dst.size()) + " rows, got " +
                                   std::to_string(n));
    }
    std::memcpy(static_cast<void*>(dst.data()), a.data(), n * sizeof(Vec3f));
}

} // namespace

void bindSimulation(py::module_& m)
{
    py::class_<PySimulation>(
        m, "Simulation",
        "A scene built into the XPBD solver and its state, stepped exactly as `sdfcloth simulate` steps it. "
        "positions/velocities/triangles are read-only numpy VIEWS onto the simulation's own arrays: they change "
        "when the simulation steps (take .copy() to keep a frame) and keep the Simulation alive. Not thread-safe: "
        "step one Simulation from one thread at a time (steps release the GIL).")
        .def(py::init<const PyScene&, int>(), py::arg("scene"), py::kw_only(), py::arg("threads") = 0,
             "Builds the cloth and exactly the effects the scene names, and measures frame 0. threads: TBB worker "
             "limit while building and stepping (0: all cores); results are bitwise the same at any count.")
        .def("step", &PySimulation::step,
             "Advances one frame (scene.frame_dt seconds in scene.substeps substeps), GIL released, and records "
             "the frame's metrics. Raises ValueError when a vertex becomes non-finite.")
        .def(
            "run",
            [](py::object self, std::optional<int> frames, py::object callback, py::object output, bool overwrite) {
                return self.cast<PySimulation&>().run(frames, callback, self, output, overwrite);
            },
            py::arg("frames") = py::none(), py::arg("callback") = py::none(), py::kw_only(),
            py::arg("output") = py::none(), py::arg("overwrite") = false,
            "Steps `frames` frames (default: until scene.frames). callback(sim) -> bool|None runs after each; "
            "returning False stops. Returns the number of frames stepped. Ctrl-C raises KeyboardInterrupt "
            "between frames. output: a folder (from frame 0) written as `sdfcloth simulate -o` writes it: frame "
            "files, metrics.csv, jitter.csv and, for a Scene.from_file, checkpoint.bin, which `sdfcloth simulate "
            "--resume` continues (a host's poses and grids are not in it); a folder holding an earlier run is "
            "refused unless overwrite=True. Stopped early, the folder gets a checkpoint of the last frame.")
        .def("write_frame", &PySimulation::writeFrame, py::arg("path"), py::arg("format") = py::none(),
             "Writes the current positions as `sdfcloth simulate` writes a frame file (OBJ with normals, or binary "
             "PLY with normals and velocities vx vy vz in m/s; format None: the scene's output.format), atomically.")
        .def("frame_file_name",
             [](const PySimulation& s, py::object dir, std::optional<int> frame) {
                 return sdfcloth::RunFolder::framePath(fspath(dir), s.scene(), frame ? *frame : s.frame());
             },
             py::arg("dir"), py::arg("frame") = py::none(),
             "'<dir>/frame.0001.obj': the CLI's file name for run frame `frame` (default: the current one), numbered from "
             "output.start_frame.")
        .def_property_readonly(
            "positions",
            [](py::object self) {
                const PySimulation& s = self.cast<const PySimulation&>();
                return readOnlyView(&s.state().x.data()->x, s.state().x.size(), 3, self);
            },
            "(V, 3) float32 vertex positions, m. Read-only view (changes as the simulation steps).")
        .def_property_readonly(
            "velocities",
            [](py::object self) {
                const PySimulation& s = self.cast<const PySimulation&>();
                return readOnlyView(&s.state().v.data()->x, s.state().v.size(), 3, self);
            },
            "(V, 3) float32 vertex velocities, m/s. Read-only view (changes as the simulation steps).")
        .def("set_positions",
             [](PySimulation& s, const py::object& a) { assignVec3(s.state().x, a, "set_positions"); },
             py::arg("positions"), "Overwrites the positions, (V, 3) m (copied).")
        .def("set_velocities",
             [](PySimulation& s, const py::object& a) { assignVec3(s.state().v, a, "set_velocities"); },
             py::arg("velocities"), "Overwrites the velocities, (V, 3) m/s (copied).")
        .def(
            "set_collider_pose",
            [](PySimulation& s, std::size_t index, const std::array<float, 3>& translate,
               const std::array<float, 3>& rotateDeg) {
                s.run().setColliderPose(index, {translate[0], translate[1], translate[2]},
                                        {rotateDeg[0], rotateDeg[1], rotateDeg[2]});
            },
            py::arg("index"), py::arg("translate") = std::array<float, 3>{0.f, 0.f, 0.f},
            py::arg("rotate_deg") = std::array<float, 3>{0.f, 0.f, 0.f},
            "Drives collider `index` (scene order) from the host: at the end of the next step() it stands at "
            "translate (m) and rotate_deg (degrees about x, then y, then z), as a scene motion key's, moving there "
            "as its track interpolates keys. The same poses written as keys, one per frame, give the same frames "
            "bit for bit (linear keys). Raises ValueError for an index out of range, a collider whose scene keys "
            "reach past the current time, or a key its track refuses (slerp: 180 degrees or more about one axis "
            "from the last).")
        .def(
            "set_collider_grid",
            [](PySimulation& s, std::size_t index, const PyGrid& grid) {
                s.run().setColliderGrid(index, grid.grid, "Grid '" + (grid.grid ? grid.grid->getName() : std::string()) + "'");
            },
            py::arg("index"), py::arg("grid"),
            "Gives vdb collider `index` the level set `grid` (an sdfcloth.Grid, in the collider's own frame) from "
            "the next step on, read as the scene reads its file (its interpolation, far field, band widened to the "
            "contact shell): a host stepping a deforming body's grids frame by frame. The field jumps between "
            "frames, with no interpolation in time. Raises ValueError for an index out of range, an analytic "
            "collider, or a grid that is not a level set.")
        .def_property_readonly(
            "triangles",
            [](py::object self) {
                const PySimulation& s = self.cast<const PySimulation&>();
                const auto& t = s.model().rest.triangles;
                return readOnlyView(t.data()->data(), t.size(), 3, self);
            },
            "(T, 3) uint32 vertex indices of the cloth's triangles. Read-only view.")
        .def_property_readonly(
            "rest_positions",
            [](py::object self) {
                const PySimulation& s = self.cast<const PySimulation&>();
                const auto& p = s.model().rest.positions;
                return readOnlyView(&p.data()->x, p.size(), 3, self);
            },
            "(V, 3) float32 rest positions, m. Read-only view.")
        .def_property_readonly(
            "inv_mass",
            [](const PySimulation& s) {
                const auto& w = s.model().invMass;
                return py::array_t<float>(w.size(), w.data());
            },
            "(V,) float32 inverse masses, 1/kg (0: pinned or kinematic). A copy.")
        .def_property_readonly("frame", &PySimulation::frame, "Frames stepped so far (0: the rest state).")
        .def_property_readonly("time", [](const PySimulation& s) { return s.state().time; }, "Simulated time, s.")
        .def_property_readonly("frame_dt", [](const PySimulation& s) { return s.scene().frameDtS(); }, "s.")
        .def_property_readonly("vertex_count", [](const PySimulation& s) { return s.model().vertexCount(); })
        .def_property_readonly("metrics", &PySimulation::metrics,
                               "Per-frame metrics (frame 0 included) as a dict of (F,) numpy arrays, one per "
                               "metrics.csv column (first_bad_vertex: -1 when none). A copy.")
        .def("metrics_csv", &PySimulation::metricsCsv, "The metrics.csv text `sdfcloth simulate` would write so far.")
        .def_property_readonly("jitter", &PySimulation::jitter,
                               "For scenes with metrics.jitter: a dict of (F,) arrays (jitter.csv's columns; NaN "
                               "where a value has no samples; trace_position_m is (F, 3)) plus 'summary'; else None.")
        .def("explain", &PySimulation::explain, "The solver's effect list with parameters, one per line.")
        .def("__repr__", [](const PySimulation& s) {
            return "Simulation('" + s.scene().sourceName + "', frame=" + std::to_string(s.frame()) + ", " +
                   std::to_string(s.model().vertexCount()) + " vertices)";
        });
}

} // namespace sdfcloth::python
