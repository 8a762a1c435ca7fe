#pragma once
// Exact geometry of the task's obstacles and workspace (paper section 3): signed Euclidean distances to a
// capped cylinder, an oriented box and a sphere. A tool of radius r collides with an obstacle exactly when
// the distance of its centre is below r: that is the obstacle "inflated by the end-effector's diameter".
#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

namespace lspbd {

//! A capped cylinder: `center` at mid-height, unit `axis`, `radius`, `height` (task units).
struct Cylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0;
  double height = 0;
};

//! A box: `center`, edge lengths `size` along its own axes, `rotation` (columns = its axes in the task frame).
struct Cuboid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
};

//! An obstacle with a name (for reports) and, for a moving one, the velocity of its pose this cycle.
struct Obstacle {
  std::string name;
  std::variant<Cylinder, Cuboid, Sphere> shape;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  //!< task units per second (translation only)
};

//! Signed distance from p to the solid: > 0 outside (the Euclidean distance to its surface), < 0 inside
//! (minus the depth), 0 on the surface. Exact for each shape.
[[nodiscard]] double signed_distance(const Cylinder& c, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Cuboid& b, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Sphere& s, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Obstacle& o, const Eigen::Vector3d& p) noexcept;

//! Outward unit normal at p: the gradient of signed_distance. Outside it points from the nearest surface
//! point to p (continuous: the shapes are convex); inside, out through the nearest face. Where the gradient
//! is undefined (a sphere's centre, a cylinder's axis, ties inside) one of the one-sided gradients is taken:
//! always a unit vector, never NaN for finite input.
[[nodiscard]] Eigen::Vector3d distance_gradient(const Cylinder& c, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] Eigen::Vector3d distance_gradient(const Cuboid& b, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] Eigen::Vector3d distance_gradient(const Sphere& s, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] Eigen::Vector3d distance_gradient(const Obstacle& o, const Eigen::Vector3d& p) noexcept;

//! The obstacles `initial` (their poses at t = 0) at time t, each moving at its constant velocity: the obstacle
//! at t is at its centre + velocity * t. `now` is sized like `initial` (allocating only when it was not) and
//! only its centres are written after that, so a control loop can call it every cycle.
void obstacles_at(const std::vector<Obstacle>& initial, double t, std::vector<Obstacle>& now);

//! A point inside the solid from which it is star-shaped (its centre: every shape here is convex), the
//! origin of the modulation's reference direction (Huber et al. 2019).
[[nodiscard]] Eigen::Vector3d reference_point(const Obstacle& o) noexcept;
//! The shape's size for the distance function Gamma: a sphere's radius, a cylinder's larger of radius and
//! half height, a box's largest half edge.
[[nodiscard]] double characteristic_radius(const Obstacle& o) noexcept;
//! Radius of the smallest sphere about reference_point() holding the solid (for cheap overlap tests).
[[nodiscard]] double bounding_radius(const Obstacle& o) noexcept;

//! The smallest signed distance from the segment a-b to the solid, and where on it (a + t (b - a), t in
//! [0, 1]). The distance along the segment is convex (every shape here is): a golden-section search to
//! 2e-4 of the segment's length, and its ends.
struct SegmentDistance {
  double distance = 0;
  double t = 0;
};
[[nodiscard]] SegmentDistance segment_distance(const Obstacle& o, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b) noexcept;

//! The distance function Gamma of the obstacle inflated by `margin` (Khansari-Zadeh & Billard 2012):
//! Gamma = 1 + (signed_distance - margin) / (characteristic_radius + margin): 1 on the inflated surface,
//! > 1 outside, growing linearly with the distance (for a sphere exactly |p - c| / (r + margin)), < 1 inside.
[[nodiscard]] double distance_gamma(const Obstacle& o, const Eigen::Vector3d& p, double margin) noexcept;

//! An axis-aligned box of the task frame: the workspace boundary.
struct Boundary {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1e300);
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const noexcept {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

}  // namespace lspbd
