// Scene: a validated scene description (docs/scene-format.md), from a JSON file or a dict.
// Both go through the library's parser, so the validation and its messages are the CLI's:
// "<source>: effects.colliders[0].thickness: must be >= 0, got -0.01".
#include "bindings.h"
#include "scene_object.h"

#include <filesystem>

#include <sdfcloth/util/errors.h>

#include <pybind11/stl.h>

namespace sdfcloth::python {

namespace {

std::shared_ptr<PyScene> fromDict(py::object d, py::object baseDir, const std::string& name)
{
    if (!py::isinstance<py::dict>(d)) {
        throw sdfcloth::FormatError(name + ": a scene must be a dict (a JSON object), got " +
                                    std::string(py::str(py::type::of(d).attr("__name__"))));
    }
    py::object json = py::module_::import("json");
    std::string text;
    try {
        // allow_nan=False: NaN/inf are not JSON; the library would refuse them anyway.
        text = py::str(json.attr("dumps")(d, py::arg("allow_nan") = false));
    } catch (py::error_already_set& e) {
        if (!e.matches(PyExc_TypeError) && !e.matches(PyExc_ValueError)) throw;
        throw sdfcloth::FormatError(name + ": not representable as JSON: " + std::string(py::str(e.value())));
    }
    auto s = std::make_shared<PyScene>();
    s->desc = parseScene(text, baseDir.is_none() ? std::string() : fspath(baseDir), name);
    return s;
}

} // namespace

void bindScene(py::module_& m)
{
    py::class_<PyScene, std::shared_ptr<PyScene>>(
        m, "Scene",
        "A validated scene (docs/scene-format.md): cloth, material, effects, frames, output. Invalid input raises "
        "FormatError or ValueError whose message names the source and the key path, as `sdfcloth simulate` does.")
        .def_static(
            "from_file",
            [](py::object path) {
                auto s = std::make_shared<PyScene>();
                s->desc = loadScene(fspath(path));
                s->filePath = std::filesystem::absolute(fspath(path)).lexically_normal().string();
                s->fileFrames = s->desc.frames;
                s->fileFormat = s->desc.output.format;
                return s;
            },
            py::arg("path"), "Reads a scene JSON file; relative paths inside resolve against its folder.")
        .def_static("from_dict", &fromDict, py::arg("scene"), py::arg("base_dir") = py::none(),
                    py::arg("name") = "scene",
                    "A scene from a dict with the JSON file's structure. Relative paths (meshes, .vdb colliders) "
                    "resolve against base_dir (default: the current directory); `name` starts error messages.")
        .def_static(
            "from_json",
            [](const std::string& text, py::object baseDir, const std::string& name) {
                auto s = std::make_shared<PyScene>();
                s->desc = parseScene(text, baseDir.is_none() ? std::string() : fspath(baseDir), name);
                return s;
            },
            py::arg("text"), py::arg("base_dir") = py::none(), py::arg("name") = "scene",
            "A scene from JSON text (as from_dict).")
        .def_property(
            "frames", [](const PyScene& s) { return s.desc.frames; },
            [](PyScene& s, int frames) {
                if (frames < 1) throw sdfcloth::ValueError(s.desc.sourceName + ": frames: must be >= 1");
                s.desc.frames = frames;
            },
            "Frames to simulate (>= 1); setting it is `sdfcloth simulate --frames`.")
        .def_property(
            "output_format", [](const PyScene& s) { return std::string(toString(s.desc.output.format)); },
            [](PyScene& s, const std::string& f) {
                if (f == "obj") s.desc.output.format = OutputFormat::Obj;
                else if (f == "ply") s.desc.output.format = OutputFormat::Ply;
                else throw sdfcloth::ValueError(s.desc.sourceName + ": output.format: must be \"obj\" or \"ply\", got \"" + f + "\"");
            },
            "'obj' or 'ply'; setting it is `sdfcloth simulate --format`.")
        .def_property_readonly("output_every", [](const PyScene& s) { return s.desc.output.every; },
                               "Write every n-th frame (and the last).")
        .def_property_readonly("frame_rate", [](const PyScene& s) { return s.desc.frameRateHz; }, "Frames per second, Hz.")
        .def_property_readonly("frame_dt", [](const PyScene& s) { return s.desc.frameDtS(); }, "One frame step, s.")
        .def_property_readonly("substeps", [](const PyScene& s) { return s.desc.substeps; })
        .def_property_readonly("duration", [](const PyScene& s) { return s.desc.durationS(); }, "frames / frame_rate, s.")
        .def_property_readonly("description", [](const PyScene& s) { return s.desc.description; })
        .def_property_readonly("source", [](const PyScene& s) { return s.desc.sourceName; },
                               "The name error messages start with (the file path, or from_dict's name).")
        .def_property_readonly("base_dir", [](const PyScene& s) { return s.desc.baseDir; })
        .def_property_readonly("colliders", [](const PyScene& s) { return s.desc.effects.colliders.size(); },
                               "Number of colliders.")
        .def("describe", [](const PyScene& s) { return describeScene(s.desc); },
             "A few lines: cloth, material and each effect with its units.")
        .def("__repr__", [](const PyScene& s) {
            return "Scene('" + s.desc.sourceName + "', frames=" + std::to_string(s.desc.frames) + ")";
        });
}

} // namespace sdfcloth::python
