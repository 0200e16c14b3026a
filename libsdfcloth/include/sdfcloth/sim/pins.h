// Pins: vertices held in place, or moved along a keyframed rigid path (kinematic handles, as in
// the paper's drag experiment).
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>
#include <sdfcloth/sim/keyframes.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace sdfcloth {

/// Holds `vertices` at their rest positions (no track) or at track(t) applied to their rest
/// positions. Sets their inverse mass to zero in `model` (so no other effect moves them), which
/// is why it takes the model before the Solver is built. Throws ValueError for an index out of
/// range or an empty list.
///
/// A scene's pins also tether the cloth to them (sim/tethers.h, made after every pin) unless
/// it says otherwise.
std::unique_ptr<Effect> makePinEffect(ClothModel& model, std::vector<std::uint32_t> vertices,
                                      std::optional<RigidTrack> track = std::nullopt);

} // namespace sdfcloth
