// Tethers (long-range attachments, Kim, Chentanez and Müller 2012): every free vertex the rest
// mesh's edges connect to a held one kept within (1 + slack) times its rest path length of the
// nearest held vertex. One XPBD iteration per substep carries a pin's hold only a few edges; at
// a long substep (one of 40 ms) or under a heavy load a hanging cloth would otherwise stretch
// to several times its length. A cloth within `slack` of its rest lengths never meets them.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>
#include <sdfcloth/util/errors.h>

#include <memory>

namespace sdfcloth {

struct TetherSettings {
    /// How far past its rest path length a vertex may get from its anchor, as a fraction
    /// (0.1: 10 %); > 0.
    float slack = 0.1f;

    /// The first field out of range ("slack"); none when all are in range.
    SettingCheck check() const;
};

/// Tethers every vertex with inverse mass > 0 to the nearest vertex `model` holds (inverse
/// mass 0: the pins set it, so this is made after them) along the rest mesh's edges, ties to
/// the lower vertex index, so the anchors depend only on the model and not on how the pins are
/// listed. Each substep, after the pins have placed their vertices (Constraints phase: the
/// effect comes after every pin), a vertex farther than its limit from its anchor's position
/// is moved back onto that distance. Vertices no held vertex reaches get none. ValueError for
/// settings out of range.
std::unique_ptr<Effect> makeTetherEffect(const ClothModel& model, const TetherSettings& settings);

} // namespace sdfcloth
