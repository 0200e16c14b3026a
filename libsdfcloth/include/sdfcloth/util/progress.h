// A progress and interrupt hook for long work (bakes, simulations), after OpenVDB's
// util::NullInterrupter, as a plain callable.
#pragma once

#include <functional>
#include <string_view>

namespace sdfcloth {

/// Called from the thread that started the work, with the stage name ("distance", "sign",
/// ...) and the fraction of the whole job done so far, in [0, 1]. Return false to interrupt:
/// the work then stops at its next check and throws InterruptedError.
using ProgressCallback = std::function<bool(std::string_view stage, float fraction)>;

} // namespace sdfcloth
