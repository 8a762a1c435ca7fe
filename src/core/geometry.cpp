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

namespace {
// A unit vector orthogonal to the unit vector a (for a point on a cylinder's axis).
Eigen::Vector3d orthogonal_to(const Eigen::Vector3d& a) noexcept {
  const Eigen::Vector3d t = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (t - t.dot(a) * a).normalized();
}
}  // namespace

Eigen::Vector3d distance_gradient(const Cylinder& c, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d d = p - c.center;
  const double h = d.dot(c.axis);
  const Eigen::Vector3d q = d - h * c.axis;
  const double rho = q.norm();
  const Eigen::Vector3d radial = rho > 0 ? Eigen::Vector3d(q / rho) : orthogonal_to(c.axis);
  const Eigen::Vector3d cap = h >= 0 ? c.axis : Eigen::Vector3d(-c.axis);
  const double dr = rho - c.radius, dh = std::abs(h) - 0.5 * c.height;
  if (dr > 0 && dh > 0) return (dr * radial + dh * cap) / std::hypot(dr, dh);  // nearest: the rim
  if (dr > 0) return radial;                                                   // the side
  if (dh > 0) return cap;                                                      // a cap
  return dr >= dh ? radial : cap;                                              // inside: out through the nearer surface
}

Eigen::Vector3d distance_gradient(const Cuboid& b, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d local = b.rotation.transpose() * (p - b.center);
  const Eigen::Vector3d sign = (local.array() >= 0).select(Eigen::Vector3d::Ones(), -Eigen::Vector3d::Ones());
  const Eigen::Vector3d q = local.cwiseAbs() - 0.5 * b.size;
  Eigen::Vector3d g;
  if (q.maxCoeff() > 0) {
    g = q.cwiseMax(0.0).cwiseProduct(sign);  // outside: from the nearest point of a face, edge or corner
    g /= g.norm();
  } else {
    Eigen::Index i = 0;
    q.maxCoeff(&i);  // inside: out through the nearest face
    g = Eigen::Vector3d::Zero();
    g(i) = sign(i);
  }
  return b.rotation * g;
}

Eigen::Vector3d distance_gradient(const Sphere& s, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d d = p - s.center;
  const double r = d.norm();
  return r > 0 ? Eigen::Vector3d(d / r) : Eigen::Vector3d::UnitZ();  // the centre: any direction is nearest
}

Eigen::Vector3d distance_gradient(const Obstacle& o, const Eigen::Vector3d& p) noexcept {
  return std::visit([&](const auto& shape) { return distance_gradient(shape, p); }, o.shape);
}

void obstacles_at(const std::vector<Obstacle>& initial, double t, std::vector<Obstacle>& now) {
  if (now.size() != initial.size()) now = initial;
  for (size_t i = 0; i < initial.size(); ++i) {
    if (now[i].shape.index() != initial[i].shape.index()) now[i] = initial[i];
    const Eigen::Vector3d c0 = std::visit([](const auto& s) { return s.center; }, initial[i].shape);
    std::visit([&](auto& s) { s.center = c0 + t * initial[i].velocity; }, now[i].shape);
    now[i].velocity = initial[i].velocity;
  }
}

Eigen::Vector3d reference_point(const Obstacle& o) noexcept {
  return std::visit([](const auto& shape) { return Eigen::Vector3d(shape.center); }, o.shape);
}

double characteristic_radius(const Obstacle& o) noexcept {
  struct {
    double operator()(const Cylinder& c) const noexcept { return std::max(c.radius, 0.5 * c.height); }
    double operator()(const Cuboid& b) const noexcept { return 0.5 * b.size.maxCoeff(); }
    double operator()(const Sphere& s) const noexcept { return s.radius; }
  } size;
  return std::visit(size, o.shape);
}

SegmentDistance segment_distance(const Obstacle& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  auto f = [&](double t) { return signed_distance(o, Eigen::Vector3d(a + t * (b - a))); };
  constexpr double g = 0.6180339887498949;
  double lo = 0, hi = 1, t1 = hi - g, t2 = g, f1 = f(t1), f2 = f(t2);
  for (int i = 0; i < 18; ++i) {  // to 0.618^18 = 2e-4 of the length
    if (f1 < f2)
      hi = t2, t2 = t1, f2 = f1, t1 = hi - g * (hi - lo), f1 = f(t1);
    else
      lo = t1, t1 = t2, f1 = f2, t2 = lo + g * (hi - lo), f2 = f(t2);
  }
  SegmentDistance best{f(0.5 * (lo + hi)), 0.5 * (lo + hi)};
  if (const double d0 = f(0); d0 < best.distance) best = {d0, 0};  // the ends, which the search only approaches
  if (const double d1 = f(1); d1 < best.distance) best = {d1, 1};
  return best;
}

double bounding_radius(const Obstacle& o) noexcept {
  struct {
    double operator()(const Cylinder& c) const noexcept { return std::hypot(c.radius, 0.5 * c.height); }
    double operator()(const Cuboid& b) const noexcept { return 0.5 * b.size.norm(); }
    double operator()(const Sphere& s) const noexcept { return s.radius; }
  } size;
  return std::visit(size, o.shape);
}

double distance_gamma(const Obstacle& o, const Eigen::Vector3d& p, double margin) noexcept {
  const double scale = std::max(characteristic_radius(o) + margin, 1e-300);  // a point obstacle: margin 0 too
  return 1.0 + (signed_distance(o, p) - margin) / scale;
}

}  // namespace lspbd
