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

/// Slack of the pins' tethers: a free vertex may be at most (1 + kTetherSlack) times its rest
/// distance along the mesh's edges from its nearest pinned vertex.
constexpr float kTetherSlack = 0.1f;

/// Holds `vertices` at their rest positions (no track) or at track(t) applied to their rest
/// positions. Sets their inverse mass to zero in `model` (so no other effect moves them), which
/// is why it takes the model before the Solver is built. Throws ValueError for an index out of
/// range or an empty list.
///
/// With `tethers` (buildSimulation sets it when the scene has a stretch effect: they are part of
/// holding the cloth to its length, and a cloth without stretch must fall freely), each free
/// vertex the edges connect to a pinned one is also tethered to the nearest (long-range
/// attachments, Kim et al. 2012): after placing the pins, a vertex farther than (1 +
/// kTetherSlack) times its rest path length from that pin is moved back onto that distance. One
/// XPBD iteration per substep carries a pin's hold only a few edges; at a long substep (one of
/// 40 ms) or a heavy load a hanging cloth would otherwise stretch to several times its length.
/// A cloth within 10% of its rest lengths never meets its tethers.
std::unique_ptr<Effect> makePinEffect(ClothModel& model, std::vector<std::uint32_t> vertices,
                                      std::optional<RigidTrack> track = std::nullopt, bool tethers = false);

} // namespace sdfcloth
