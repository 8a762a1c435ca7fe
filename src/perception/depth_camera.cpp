#include "lspbd/perception/depth_camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::perception {

using detail::cat;
using Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string text(const Vector3d& v) { return cat("(", v.x(), ", ", v.y(), ", ", v.z(), ")"); }

[[noreturn]] void refuse(const std::string& what) { throw InvalidArgument(cat("depth camera: ", what)); }

void check_range(const char* field, double value, double lo, double hi, const char* range) {
  if (!(value >= lo && value <= hi)) refuse(cat(field, " = ", value, " must be ", range));
}

// The entering root of the infinite cylinder |w + t dp| = r about an axis (w, dp: the origin's offset and the
// direction, both without their axis components), +inf if the ray does not enter it. Only an origin outside
// the infinite cylinder enters through its side; the stable form avoids cancellation on far, grazing rays.
double side_entry(const Vector3d& w, const Vector3d& dp, double r) noexcept {
  const double b = w.dot(dp), c = w.squaredNorm() - r * r;
  if (c <= 0 || b >= 0) return kInf;
  const double disc = b * b - dp.squaredNorm() * c;
  if (disc < 0) return kInf;
  return c / (-b + std::sqrt(disc));
}

// Uniform in [0, 1) and a standard normal (Box-Muller) from the raw engine output, which the standard fixes,
// unlike the distributions' algorithms: a seed gives the same frame with any standard library.
double uniform(std::mt19937_64& rng) noexcept { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double normal(std::mt19937_64& rng) noexcept {
  const double u1 = 1.0 - uniform(rng), u2 = uniform(rng);  // u1 in (0, 1]: a finite log
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Vector3d direction(const DepthCamera& c) noexcept { return (c.look_at - c.position).normalized(); }

// The ray through (u, v) for axes R and focal length f (pixels), without validating.
Vector3d ray(const DepthCamera& c, const Eigen::Matrix3d& R, double f, double u, double v) noexcept {
  return (R * Vector3d((u - 0.5 * c.width) / f, (v - 0.5 * c.height) / f, 1.0)).normalized();
}

void validate(const std::vector<Capsule>& occluders) {
  for (size_t i = 0; i < occluders.size(); ++i) {
    const Capsule& k = occluders[i];
    if (!k.a.allFinite() || !k.b.allFinite())
      refuse(cat("occluders[", i, "] has a non-finite end: a = ", text(k.a), ", b = ", text(k.b)));
    if (!(k.radius >= 0 && std::isfinite(k.radius)))
      refuse(cat("occluders[", i, "].radius = ", k.radius, " must be finite and >= 0"));
  }
}

}  // namespace

void validate(const DepthCamera& c) {
  if (c.width < 1 || c.width > 4096) refuse(cat("width = ", c.width, " must be in [1, 4096] pixels"));
  if (c.height < 1 || c.height > 4096) refuse(cat("height = ", c.height, " must be in [1, 4096] pixels"));
  if (!(c.fov_x > 0 && c.fov_x < M_PI)) refuse(cat("fov_x = ", c.fov_x, " rad must be in (0, pi)"));
  if (!(c.rate > 0 && std::isfinite(c.rate))) refuse(cat("rate = ", c.rate, " Hz must be finite and > 0"));
  if (!c.position.allFinite()) refuse(cat("position = ", text(c.position), " must be finite"));
  if (!c.look_at.allFinite()) refuse(cat("look_at = ", text(c.look_at), " must be finite"));
  const Vector3d view = c.look_at - c.position;
  if (!(view.norm() > 0) || !view.normalized().allFinite())
    refuse(cat("look_at = ", text(c.look_at), " must differ from position = ", text(c.position)));
  if (!c.up.allFinite() || !(c.up.norm() > 0)) refuse(cat("up = ", text(c.up), " must be a finite, non-zero vector"));
  // Below about 0.06 degrees from the view the image's roll is ill-defined.
  if (!(view.normalized().cross(c.up.normalized()).norm() > 1e-3))
    refuse(cat("up = ", text(c.up), " is parallel to the view direction ", text(view.normalized()),
               ": give a direction across the view"));
  if (!(c.min_range >= 0 && std::isfinite(c.min_range)))
    refuse(cat("min_range = ", c.min_range, " must be finite and >= 0"));
  if (!(c.max_range > c.min_range))
    refuse(cat("max_range = ", c.max_range, " must be greater than min_range = ", c.min_range));
  if (!(c.noise >= 0 && std::isfinite(c.noise))) refuse(cat("noise = ", c.noise, " must be finite and >= 0"));
  if (!(c.noise_quadratic >= 0 && std::isfinite(c.noise_quadratic)))
    refuse(cat("noise_quadratic = ", c.noise_quadratic, " must be finite and >= 0"));
  check_range("dropout", c.dropout, 0, 1, "in [0, 1] (a probability)");
  if (!(c.latency >= 0 && std::isfinite(c.latency))) refuse(cat("latency = ", c.latency, " s must be finite and >= 0"));
}

Eigen::Matrix3d camera_axes(const DepthCamera& c) {
  validate(c);
  const Vector3d z = direction(c);
  const Vector3d x = z.cross(c.up).normalized();  // right: the view crossed with up
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;  // down = view x right, so that (right, down, view) is right-handed
  return R;
}

double focal_length(const DepthCamera& c) {
  validate(c);
  return 0.5 * c.width / std::tan(0.5 * c.fov_x);
}

Vector3d pixel_ray(const DepthCamera& c, double u, double v) { return ray(c, camera_axes(c), focal_length(c), u, v); }

std::optional<Vector3d> project(const DepthCamera& c, const Eigen::Matrix3d& R, double f, const Vector3d& p) noexcept {
  const Vector3d q = R.transpose() * (p - c.position);
  if (!(q.z() > 0)) return std::nullopt;
  return Vector3d(f * q.x() / q.z() + 0.5 * c.width, f * q.y() / q.z() + 0.5 * c.height, q.z());
}

double ray_hit(const Sphere& s, const Vector3d& o, const Vector3d& d) noexcept {
  const Vector3d oc = o - s.center;
  const double b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius;
  if (c <= 0) return 0;
  if (b >= 0) return kInf;  // outside and moving away
  const double disc = b * b - c;
  if (disc < 0) return kInf;
  return c / (-b + std::sqrt(disc));  // the nearer root, free of cancellation
}

double ray_hit(const Cuboid& box, const Vector3d& o, const Vector3d& d) noexcept {
  const Vector3d p = box.rotation.transpose() * (o - box.center), q = box.rotation.transpose() * d;
  const Vector3d h = 0.5 * box.size;
  double t0 = 0, t1 = kInf;  // t0 = 0: an origin inside returns 0
  for (int i = 0; i < 3; ++i) {
    if (q[i] == 0) {  // parallel to this slab: inside it or never
      if (std::abs(p[i]) > h[i]) return kInf;
      continue;
    }
    double a = (-h[i] - p[i]) / q[i], b = (h[i] - p[i]) / q[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kInf;
  }
  return t0;
}

double ray_hit(const Cylinder& c, const Vector3d& o, const Vector3d& d) noexcept {
  if (signed_distance(c, o) <= 0) return 0;
  const Vector3d oc = o - c.center;
  const double h0 = oc.dot(c.axis), dh = d.dot(c.axis), half = 0.5 * c.height;
  const Vector3d w = oc - h0 * c.axis, dp = d - dh * c.axis;
  double best = side_entry(w, dp, c.radius);
  if (std::isfinite(best) && std::abs(h0 + best * dh) > half) best = kInf;  // the side beyond a cap
  if (dh != 0) {
    for (const double cap : {-half, half}) {
      const double t = (cap - h0) / dh;
      if (t >= 0 && t < best && (w + t * dp).squaredNorm() <= c.radius * c.radius) best = t;
    }
  }
  return best;
}

double ray_hit(const Capsule& k, const Vector3d& o, const Vector3d& d) noexcept {
  // The union of a finite cylinder and two spheres: its first point is the first of theirs, and the cylinder's
  // caps lie inside the spheres, so only its side counts.
  double best = std::min(ray_hit(Sphere{k.a, k.radius}, o, d), ray_hit(Sphere{k.b, k.radius}, o, d));
  const Vector3d ab = k.b - k.a;
  const double length = ab.norm();
  if (best == 0 || !(length > 0)) return best;
  const Vector3d axis = ab / length, oa = o - k.a;
  const double h0 = oa.dot(axis), dh = d.dot(axis);
  if (h0 >= 0 && h0 <= length && (oa - h0 * axis).norm() <= k.radius) return 0;
  const double t = side_entry(oa - h0 * axis, d - dh * axis, k.radius);
  if (t < best) {
    const double h = h0 + t * dh;
    if (h >= 0 && h <= length) best = t;
  }
  return best;
}

double ray_hit(const Obstacle& o, const Vector3d& origin, const Vector3d& dir) noexcept {
  return std::visit([&](const auto& shape) { return ray_hit(shape, origin, dir); }, o.shape);
}

DepthFrame capture(const DepthCamera& camera, const RayCast& hit, double time, std::mt19937_64& rng) {
  if (!std::isfinite(time)) refuse(cat("capture time = ", time, " s must be finite"));
  const Eigen::Matrix3d R = camera_axes(camera);
  const double f = focal_length(camera);
  const Vector3d view = R.col(2);
  DepthFrame frame;
  frame.time = time;
  frame.depth.setConstant(camera.height, camera.width, std::numeric_limits<double>::quiet_NaN());
  std::vector<Vector3d> points;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Vector3d d = ray(camera, R, f, u + 0.5, v + 0.5);
      const double t = hit(camera.position, d);
      if (!std::isfinite(t)) continue;
      const double cos_view = d.dot(view);
      const double z_true = t * cos_view;
      double z = z_true;
      if (camera.noise > 0 || camera.noise_quadratic > 0)
        z += (camera.noise + camera.noise_quadratic * z_true * z_true) * normal(rng);
      if (camera.dropout > 0 && uniform(rng) < camera.dropout) continue;
      if (!(z > 0) || z < camera.min_range || z > camera.max_range) continue;
      frame.depth(v, u) = z;
      points.push_back(camera.position + (z / cos_view) * d);
    }
  }
  frame.points.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) frame.points.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return frame;
}

RayCast solids_cast(const std::vector<Obstacle>& solids, const std::vector<Capsule>& occluders) {
  return [solids, occluders](const Vector3d& origin, const Vector3d& d) {
    double t = kInf;
    for (const Obstacle& o : solids) t = std::min(t, ray_hit(o, origin, d));
    for (const Capsule& k : occluders) t = std::min(t, ray_hit(k, origin, d));
    return t;
  };
}

DepthFrame capture(const DepthCamera& camera, const std::vector<Obstacle>& scene, double time, std::mt19937_64& rng,
                   const std::vector<Capsule>& occluders) {
  if (!std::isfinite(time)) refuse(cat("capture time = ", time, " s must be finite"));
  validate(occluders);
  std::vector<Obstacle> now;
  obstacles_at(scene, time, now);
  return capture(camera, solids_cast(now, occluders), time, rng);
}

}  // namespace lspbd::perception
