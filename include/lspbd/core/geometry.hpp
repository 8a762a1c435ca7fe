#pragma once
// Exact geometry of the task's obstacles and workspace (paper section 3): signed Euclidean distances to a
// capped cylinder, an oriented box and a sphere. A tool of radius r collides with an obstacle exactly when
// the distance of its centre is below r: that is the obstacle "inflated by the end-effector's diameter".
#include <Eigen/Core>
#include <string>
#include <variant>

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

//! An obstacle with a name (for reports).
struct Obstacle {
  std::string name;
  std::variant<Cylinder, Cuboid, Sphere> shape;
};

//! Signed distance from p to the solid: > 0 outside (the Euclidean distance to its surface), < 0 inside
//! (minus the depth), 0 on the surface. Exact for each shape.
[[nodiscard]] double signed_distance(const Cylinder& c, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Cuboid& b, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Sphere& s, const Eigen::Vector3d& p) noexcept;
[[nodiscard]] double signed_distance(const Obstacle& o, const Eigen::Vector3d& p) noexcept;

//! An axis-aligned box of the task frame: the workspace boundary.
struct Boundary {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1e300);
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const noexcept {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

}  // namespace lspbd
