// Linear velocity damping: v *= exp(-c h) each substep, the same decay per second whatever the
// substep count.
#pragma once

#include <sdfcloth/sim/effect.h>

#include <memory>

namespace sdfcloth {

/// coefficient c in 1/s (>= 0): velocities decay as exp(-c t).
std::unique_ptr<Effect> makeDampingEffect(float coefficientPerSecond);

} // namespace sdfcloth
