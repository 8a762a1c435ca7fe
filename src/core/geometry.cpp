#include "lspbd/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace lspbd {

double signed_distance(const Cylinder& c, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d d = p - c.center;
  const double h = d.dot(c.axis);
  const double rho = (d - h * c.axis).norm();
  const double dr = rho - c.radius, dh = std::abs(h) - 0.5 * c.height;
  // Outside: distance to the nearest of side, cap and rim; inside: the smaller depth.
  return std::min(std::max(dr, dh), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dh, 0.0));
}

double signed_distance(const Cuboid& b, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d q = (b.rotation.transpose() * (p - b.center)).cwiseAbs() - 0.5 * b.size;
  return std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm();
}

double signed_distance(const Sphere& s, const Eigen::Vector3d& p) noexcept { return (p - s.center).norm() - s.radius; }

double signed_distance(const Obstacle& o, const Eigen::Vector3d& p) noexcept {
  return std::visit([&](const auto& shape) { return signed_distance(shape, p); }, o.shape);
}

}  // namespace lspbd
