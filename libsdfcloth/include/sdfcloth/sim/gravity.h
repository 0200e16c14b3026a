// Gravity: a uniform acceleration on every free vertex.
#pragma once

#include <sdfcloth/sim/effect.h>

#include <memory>

namespace sdfcloth {

/// v += h * g for vertices with inverse mass > 0. acceleration in m/s^2 (default -9.81 Y).
std::unique_ptr<Effect> makeGravityEffect(const Vec3f& acceleration = {0.f, -9.81f, 0.f});

} // namespace sdfcloth
