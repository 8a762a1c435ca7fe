#pragma once
// Obstacle avoidance by modulation of the dynamical system (Khansari-Zadeh & Billard 2012, "A dynamical
// system approach to realtime obstacle avoidance", Autonomous Robots 32; with the reference direction and
// tail-effect removal of Huber, Billard & Slotine 2019, "Avoidance of convex and concave obstacles with
// convergence ensured through contraction", RA-L 4). The velocity the model asks for is reshaped near each
// obstacle so that its normal component vanishes on the obstacle's surface inflated by a margin, and is
// left alone far away: xdot = M(x) (f(x) - xdot_obs) + xdot_obs, M = E D E^-1. docs/design.md, "Obstacle
// avoidance (modulation)".
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "lspbd/core/geometry.hpp"

namespace lspbd {

struct ModulationParams {
  bool enabled = false;  //!< off: the motion is the model's (the paper's evaluation measures it unguarded)
  //! Units: the tool's radius plus a safety distance. Each obstacle is inflated by it; the tool centre keeps
  //! signed_distance >= margin.
  double margin = 0;
  //! rho > 0: the eigenvalues are 1 -/+ 1 / Gamma^(1/rho) (KZB 2012); a larger rho reacts farther out.
  double reactivity = 1;
  //! false (Huber 2019): no slowing along the reference direction once the motion moves away from the
  //! obstacle, so it does not drag behind it. true: KZB 2012's plain modulation everywhere.
  bool tail_effect = false;
};

//! The diagonal of D for one obstacle (KZB 2012): reference (normal) and tangent eigenvalues.
struct ModulationEigenvalues {
  double reference, tangent;
};
[[nodiscard]] ModulationEigenvalues modulation_eigenvalues(double gamma, double reactivity) noexcept;

//! What modulate() found at x.
struct ModulationResult {
  double gamma = std::numeric_limits<double>::infinity();  //!< smallest Gamma over the obstacles (1: on a surface)
  int nearest = -1;                                        //!< the obstacle of that Gamma (-1: none)
  bool inside = false;         //!< x inside that inflated obstacle: v replaced by the escape along its normal
  bool speed_limited = false;  //!< max_speed shortened the tangential part to keep the escape (moving obstacle)
};

//! Modulates the velocity v (in: the model's, out: the avoiding one) at x for all obstacles, inflated by
//! params.margin. Outside every obstacle: one obstacle gives M (v - xdot_obs) + xdot_obs (KZB 2012, moving obstacles);
//! several are combined as the reference implementation does, weights ((Gamma_min - 1)/(Gamma_k - 1))^2
//! normalised, the modulated relative velocities' directions averaged on the unit sphere about v's and their
//! magnitudes averaged, the obstacles' velocities averaged with the same weights. Inflated obstacles that
//! overlap share a reference point in their intersection (Huber 2019). Inside an inflated
//! obstacle (it moved onto x): v = s n, along its outward normal, s = |v| + max(n . xdot_obs, 0), at most
//! max_speed. max_speed > 0 with an approaching moving obstacle: a too-fast result keeps its normal
//! component and loses tangential speed first, so that the limit does not push it into the obstacle.
//! Allocation-free; v stays finite for finite input.
ModulationResult modulate(const Eigen::Ref<const Eigen::Vector3d>& x, Eigen::Ref<Eigen::Vector3d> v,
                          const std::vector<Obstacle>& obstacles, const ModulationParams& params,
                          double max_speed = 0) noexcept;

//! What keep_outside() did to a step.
enum class Barrier {
  Clear,  //!< the step ends outside every inflated obstacle: left as it was
  Slid,   //!< it would have ended inside one: moved onto that inflated surface (the motion slides along it)
  Held,   //!< no such move cleared every obstacle (wedged between two): the step is not taken
};
[[nodiscard]] const char* to_string(Barrier barrier) noexcept;

//! The guarantee behind the modulation, for any model (the paper's kinds cannot avoid by themselves and a
//! discrete step can cut into a surface the modulated velocity only grazes): the step from `from` to `x` over
//! `dt` must end at signed distance >= margin from every obstacle, each where it is at the step's end (its
//! centre + velocity dt). An obstacle that `from` is already inside (it moved onto the motion faster than the
//! motion may move) is left to the modulation's escape along its normal, within the speed limit. A violating end is
//! projected onto the violated inflated surface along its normal (exact for the convex shapes: the distance grows one
//! for one along it), at most 8 passes over the obstacles; when that does not clear them all, x = from.
//! Allocation-free, never NaN for finite input.
Barrier keep_outside(const Eigen::Ref<const Eigen::Vector3d>& from, Eigen::Ref<Eigen::Vector3d> x,
                     const std::vector<Obstacle>& obstacles, double margin, double dt) noexcept;

//! The matrix M = E D E^-1 of one obstacle at x, built explicitly (KZB 2012; E's first column the reference
//! direction from `reference`, as Huber 2019 has it): E = [r, e_1, e_2], e_i an orthonormal basis of
//! the plane orthogonal to the normal. Without the tail-effect rule (it depends on the velocity). For tests
//! and inspection; x outside the inflated obstacle.
[[nodiscard]] Eigen::Matrix3d modulation_matrix(const Eigen::Vector3d& x, const Obstacle& obstacle,
                                                const ModulationParams& params, const Eigen::Vector3d& reference);

}  // namespace lspbd
