// The C++ object behind sdfcloth.Scene (shared with simulation.cpp).
#pragma once

#include "bindings.h"

#include <sdfcloth/scene/scene.h>

namespace sdfcloth::python {

struct PyScene {
    SceneDesc desc;
    /// Scene.from_file's path, and the file's own frames and output format (the setters are
    /// `simulate --frames` / `--format`): a run into a folder checkpoints against them, so
    /// `sdfcloth simulate --resume` continues it. Empty for from_dict / from_json scenes.
    std::string filePath;
    int fileFrames = 0;
    OutputFormat fileFormat = OutputFormat::Obj;
};

} // namespace sdfcloth::python
