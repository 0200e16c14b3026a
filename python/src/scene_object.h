// The C++ object behind sdfcloth.Scene (shared with simulation.cpp).
#pragma once

#include "bindings.h"

#include <sdfcloth/scene/scene.h>

namespace sdfcloth::python {

struct PyScene {
    SceneDesc desc;
};

} // namespace sdfcloth::python
