// Wind: aerodynamic drag and lift per triangle against a uniform wind (the flat-plate model
// used by production cloth solvers): each triangle feels a force from the air's velocity
// relative to it, split evenly between its three corners.
#pragma once

#include <sdfcloth/cloth/model.h>
#include <sdfcloth/sim/effect.h>

#include <memory>

namespace sdfcloth {

/// Per triangle, with u = windVelocity - (v0 + v1 + v2) / 3 the air's velocity relative to the
/// triangle, n its unit normal (from the current positions), n_s = n oriented so that
/// u . n_s >= 0, A its current area and rho the air density:
///   drag  F_d = 1/2 rho C_d A |u . n| (u . n) n                     (normal to the triangle)
///   lift  F_l = 1/2 rho C_l A |u| (u . n_s) (n_s - (n_s . u^) u^)   (perpendicular to u, in
///         the plane of n and u; magnitude 1/2 rho C_l A |u|^2 cos(t) sin(t), t the angle
///         between u and n: zero when u is along n or in the triangle's plane).
/// A third of F_d + F_l goes to each corner: v += h F / 3 * invMass for corners with
/// invMass > 0. Degenerate (zero-area) triangles feel nothing.
///
/// Joins the Forces phase. Per-triangle forces are computed in parallel into their own array,
/// then gathered per vertex in a fixed order (a sorted vertex -> triangle table built here), so
/// the result is bitwise identical at any thread count.
///
/// windVelocity in m/s (finite), drag and lift dimensionless (finite, >= 0), airDensity in
/// kg/m^3 (finite, > 0). Throws ValueError for any of these out of range, or a triangle index
/// out of range of the model's vertices.
std::unique_ptr<Effect> makeWindEffect(const ClothModel& model, Vec3f windVelocity, float drag, float lift,
                                       float airDensity);

} // namespace sdfcloth
