// The simulated depth camera: ray-solid intersections against closed forms and against sphere tracing of the
// exact signed distances, frames of a known wall (depth, noise, dropout, ranges), occlusion and validation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "lspbd/core/error.hpp"
#include "lspbd/perception/depth_camera.hpp"

using namespace lspbd;
using namespace lspbd::perception;
using Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Obstacle obstacle(auto shape) { return Obstacle{"o", shape, Vector3d::Zero()}; }

// A wall of thickness 10 whose near face is `distance` ahead of the camera along its view, facing it.
Obstacle wall(const DepthCamera& c, double distance) {
  const Vector3d f = (c.look_at - c.position).normalized();
  const Vector3d e1 = f.cross(Vector3d::UnitZ()).normalized(), e2 = f.cross(e1);
  Eigen::Matrix3d R;
  R << f, e1, e2;
  return obstacle(Cuboid{c.position + (distance + 5) * f, Vector3d(10, 1e5, 1e5), R});
}

// Distance from p to the capsule, written here from its definition.
double capsule_distance(const Capsule& k, const Vector3d& p) {
  const Vector3d ab = k.b - k.a;
  const double h = ab.squaredNorm() > 0 ? std::clamp((p - k.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - k.a - h * ab).norm() - k.radius;
}

// The first root of a sphere (centre c, radius r) on the ray from the origin along d, or inf.
double sphere_root(const Vector3d& c, double r, const Vector3d& d) {
  const double b = c.dot(d), disc = b * b - c.squaredNorm() + r * r;
  return disc < 0 || b < 0 ? kInf : b - std::sqrt(disc);
}

bool same_frame(const DepthFrame& a, const DepthFrame& b) {
  const auto na = a.depth.array().isNaN(), nb = b.depth.array().isNaN();
  return (na == nb).all() && (na.select(0.0, a.depth.array()) == nb.select(0.0, b.depth.array())).all() &&
         a.points == b.points;
}

}  // namespace

TEST(DepthCamera, SphereClosedForms) {
  const Sphere s{Vector3d(10, 20, 30), 5};
  EXPECT_NEAR(ray_hit(s, Vector3d(110, 20, 30), -Vector3d::UnitX()), 95.0, 1e-12);  // |o - c| - r
  const Vector3d o(40, -60, 90), d = (s.center - o).normalized();
  EXPECT_NEAR(ray_hit(s, o, d), (s.center - o).norm() - 5, 1e-12);
  EXPECT_EQ(ray_hit(s, Vector3d(110, 25.000001, 30), -Vector3d::UnitX()), kInf);  // passes just outside
  EXPECT_EQ(ray_hit(s, Vector3d(110, 20, 30), Vector3d::UnitX()), kInf);          // behind the origin
  EXPECT_EQ(ray_hit(s, Vector3d(11, 21, 29), Vector3d::UnitY()), 0.0);            // from inside
}

TEST(DepthCamera, BoxAlongEachAxisAndRotated) {
  const Cuboid b{Vector3d(1, 2, 3), Vector3d(20, 40, 60), Eigen::Matrix3d::Identity()};
  for (int i = 0; i < 3; ++i) {
    for (const double sign : {-1.0, 1.0}) {
      const Vector3d o = b.center + sign * 100 * Vector3d::Unit(i);
      EXPECT_NEAR(ray_hit(b, o, -sign * Vector3d::Unit(i)), 100 - b.size[i] / 2, 1e-12) << i << " " << sign;
      EXPECT_EQ(ray_hit(b, o, sign * Vector3d::Unit(i)), kInf);
    }
  }
  EXPECT_EQ(ray_hit(b, Vector3d(-100, 2, 34), Vector3d::UnitX()), kInf);  // parallel, above the top face
  EXPECT_EQ(ray_hit(b, Vector3d(0, 0, 0), Vector3d::UnitZ()), 0.0);
  // 45 degrees about z: the ray along x meets the vertical edge at 10 sqrt(2) from the centre.
  const Cuboid r{Vector3d::Zero(), Vector3d(20, 20, 20),
                 Eigen::AngleAxisd(M_PI / 4, Vector3d::UnitZ()).toRotationMatrix()};
  EXPECT_NEAR(ray_hit(r, Vector3d(-100, 0, 3), Vector3d::UnitX()), 100 - 10 * std::sqrt(2.0), 1e-12);
  // Offset by 5 in y, the ray meets a face at x = -(10 sqrt(2) - 5).
  EXPECT_NEAR(ray_hit(r, Vector3d(-100, 5, 3), Vector3d::UnitX()), 100 - (10 * std::sqrt(2.0) - 5), 1e-12);
  EXPECT_EQ(ray_hit(r, Vector3d(-100, 14.2, 3), Vector3d::UnitX()), kInf);  // beyond the corner at 14.14
}

TEST(DepthCamera, CylinderSideCapAndRim) {
  const Cylinder c{Vector3d::Zero(), Vector3d::UnitZ(), 10, 40};  // caps at z = +-20
  EXPECT_NEAR(ray_hit(c, Vector3d(-100, 0, 5), Vector3d::UnitX()), 90.0, 1e-12);
  EXPECT_NEAR(ray_hit(c, Vector3d(-100, 6, 5), Vector3d::UnitX()), 100 - 8.0, 1e-12);  // sqrt(100 - 36)
  EXPECT_NEAR(ray_hit(c, Vector3d(0, 3, 100), -Vector3d::UnitZ()), 80.0, 1e-12);
  const Vector3d d = Vector3d(0.05, 0, -1).normalized();  // oblique onto the top cap, 4 off the axis
  EXPECT_NEAR(ray_hit(c, Vector3d(0, 0, 100), d), 80 * std::sqrt(1 + 0.05 * 0.05), 1e-12);
  EXPECT_EQ(ray_hit(c, Vector3d(-100, 0, 21), Vector3d::UnitX()), kInf);  // above the rim
  EXPECT_EQ(ray_hit(c, Vector3d(11, 0, 100), -Vector3d::UnitZ()), kInf);  // beside the cap
  EXPECT_EQ(ray_hit(c, Vector3d(0, 0, 100), Vector3d::UnitZ()), kInf);
  EXPECT_EQ(ray_hit(c, Vector3d(1, 1, 19), Vector3d::UnitX()), 0.0);
  // A tilted axis: the same hit in its own frame.
  const Vector3d axis = Vector3d(1, 1, 0).normalized(), side = Vector3d::UnitZ();
  const Cylinder t{Vector3d(5, 5, 5), axis, 10, 40};
  EXPECT_NEAR(ray_hit(t, t.center + 3 * axis + 50 * side, -side), 40.0, 1e-12);
  EXPECT_NEAR(ray_hit(obstacle(t), t.center + 60 * axis, -axis), 40.0, 1e-12);
}

TEST(DepthCamera, CapsuleSideEndsAndInside) {
  const Capsule k{Vector3d(0, 0, -20), Vector3d(0, 0, 20), 10};
  EXPECT_NEAR(ray_hit(k, Vector3d(-100, 0, 0), Vector3d::UnitX()), 90.0, 1e-12);
  EXPECT_NEAR(ray_hit(k, Vector3d(0, 0, 100), -Vector3d::UnitZ()), 70.0, 1e-12);
  EXPECT_NEAR(ray_hit(k, Vector3d(-100, 0, 25), Vector3d::UnitX()), 100 - std::sqrt(75.0), 1e-12);
  EXPECT_EQ(ray_hit(k, Vector3d(-100, 0, 31), Vector3d::UnitX()), kInf);
  EXPECT_EQ(ray_hit(k, Vector3d(3, 0, 0), Vector3d::UnitX()), 0.0);
  EXPECT_EQ(ray_hit(k, Vector3d(0, 0, 27), Vector3d::UnitX()), 0.0);  // inside an end sphere
  const Capsule ball{Vector3d(1, 2, 3), Vector3d(1, 2, 3), 4};        // a degenerate segment: a sphere
  EXPECT_NEAR(ray_hit(ball, Vector3d(1, 2, 53), -Vector3d::UnitZ()), 46.0, 1e-12);
}

// Random solids and rays (many aimed at the solid, so that hits, misses and grazing rays all occur): every
// hit is on the surface with the ray outside before it, sphere tracing of the signed distance (which never
// passes the first surface point) agrees with it, and a miss stays outside all along.
TEST(DepthCamera, RandomRaysAgreeWithSignedDistance) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  std::normal_distribution<double> N;
  const double scale = 100, tol = 1e-9 * scale;
  const auto rotation = [&] { return Eigen::Quaterniond(N(rng), N(rng), N(rng), N(rng)).normalized().matrix(); };
  const auto rand3 = [&](double a) { return Vector3d(a * U(rng), a * U(rng), a * U(rng)); };
  int hits = 0, misses = 0, inside = 0, traced = 0;
  for (int i = 0; i < 2000; ++i) {
    std::function<double(const Vector3d&)> sd;
    std::function<double(const Vector3d&, const Vector3d&)> hit;
    const Vector3d centre = rand3(30);
    double extent = 0;
    const int kind = i % 4;
    if (kind < 3) {
      Obstacle o;
      if (kind == 0) o = obstacle(Sphere{centre, 10 + 40 * P(rng)});
      if (kind == 1)
        o = obstacle(Cuboid{centre, Vector3d(5 + 75 * P(rng), 5 + 75 * P(rng), 5 + 75 * P(rng)), rotation()});
      if (kind == 2) o = obstacle(Cylinder{centre, rotation().col(0), 5 + 35 * P(rng), 5 + 95 * P(rng)});
      sd = [o](const Vector3d& p) { return signed_distance(o, p); };
      hit = [o](const Vector3d& a, const Vector3d& d) { return ray_hit(o, a, d); };
      extent = bounding_radius(o);
    } else {
      const Vector3d half = rand3(40);
      const Capsule k{centre - half, centre + half, 3 + 30 * P(rng)};
      sd = [k](const Vector3d& p) { return capsule_distance(k, p); };
      hit = [k](const Vector3d& a, const Vector3d& d) { return ray_hit(k, a, d); };
      extent = half.norm() + k.radius;
    }
    const Vector3d o = i % 10 == 0 ? Vector3d(centre + rand3(0.5 * extent)) : rand3(150);
    const Vector3d d = i % 5 == 0 ? rand3(1).normalized() : Vector3d(centre + rand3(0.7 * extent) - o).normalized();
    const double t = hit(o, d);
    if (sd(o) < -1e-12) EXPECT_EQ(t, 0.0) << i;
    if (t == 0) {
      EXPECT_LE(sd(o), tol) << i;
      ++inside;
    } else if (std::isfinite(t)) {
      ++hits;
      EXPECT_LT(std::abs(sd(o + t * d)), tol) << i << " t " << t;
      EXPECT_GT(sd(o + 0.5 * t * d), 0.0) << i;
      EXPECT_GT(sd(o + 0.99 * t * d), 0.0) << i;
      for (int j = 1; j < 100; ++j) EXPECT_GT(sd(o + (j / 100.0) * t * d), 0.0) << i << " " << j;
      double s = 0;  // sphere tracing: each step is a lower bound on the way to the surface
      for (int j = 0; j < 200000 && sd(o + s * d) > tol && s <= t + tol; ++j) s += sd(o + s * d);
      EXPECT_LE(s, t + tol) << i;
      if (sd(o + s * d) <= tol) {
        ++traced;  // between the traced entry and t the ray is outside (convex): t is the entry, not the exit
        EXPECT_GT(sd(o + 0.5 * (s + t) * d), -tol) << i << " traced " << s << " t " << t;
      }
    } else {
      ++misses;
      for (int j = 0; j <= 2000; ++j) EXPECT_GT(sd(o + (j * 10 * scale / 2000) * d), -tol) << i << " " << j;
    }
  }
  EXPECT_GT(hits, 600);
  EXPECT_GT(misses, 300);
  EXPECT_GT(inside, 50);
  EXPECT_GT(traced, hits * 9 / 10);
}

TEST(DepthCamera, PixelRayCentreAndFieldOfView) {
  DepthCamera c;
  c.position = Vector3d(100, 200, 300);
  c.look_at = Vector3d(400, -100, 500);
  const Vector3d f = (c.look_at - c.position).normalized();
  EXPECT_LT((pixel_ray(c, c.width / 2.0, c.height / 2.0) - f).norm(), 1e-12);
  const Vector3d left = pixel_ray(c, 0, c.height / 2.0), right = pixel_ray(c, c.width, c.height / 2.0);
  EXPECT_NEAR(std::acos(left.dot(right)), c.fov_x, 1e-12);
  EXPECT_GT(right.dot(f.cross(c.up)), 0.0);  // columns grow to the right
  const Vector3d top = pixel_ray(c, c.width / 2.0, 0), bottom = pixel_ray(c, c.width / 2.0, c.height);
  EXPECT_GT(top.dot(c.up), bottom.dot(c.up));  // rows grow downwards
  EXPECT_NEAR(std::acos(top.dot(bottom)), 2 * std::atan(c.height / double(c.width) * std::tan(c.fov_x / 2)), 1e-12);
  EXPECT_NEAR(pixel_ray(c, 3.5, 7.5).norm(), 1.0, 1e-15);
}

TEST(DepthCamera, FrontoParallelWallHasConstantDepth) {
  DepthCamera c;
  c.position = Vector3d(100, -50, 300);
  c.look_at = c.position + Vector3d(1, 0.5, -0.2);
  const Vector3d f = (c.look_at - c.position).normalized();
  const Obstacle w = wall(c, 1000);
  std::mt19937_64 rng(1);
  const DepthFrame frame = capture(c, {w}, 0.0, rng);
  ASSERT_EQ(frame.depth.rows(), 120);
  ASSERT_EQ(frame.depth.cols(), 160);
  ASSERT_EQ(frame.points.rows(), 19200);
  EXPECT_LT((frame.depth.array() - 1000).abs().maxCoeff(), 1e-9);
  for (Eigen::Index i = 0; i < frame.points.rows(); ++i) {
    const Vector3d p = frame.points.row(i).transpose();
    EXPECT_NEAR((p - c.position).dot(f), 1000, 1e-9);
    EXPECT_LT(std::abs(signed_distance(w, p)), 1e-9);
  }
}

TEST(DepthCamera, NoiseDropoutAndSeeds) {
  DepthCamera c;
  c.noise = 2;
  const std::vector<Obstacle> scene{wall(c, 1000)};
  const auto residual_std = [&](const DepthCamera& cam) {
    std::mt19937_64 rng(42);
    const Eigen::ArrayXd r = (capture(cam, scene, 0, rng).depth.array() - 1000).reshaped();
    EXPECT_EQ(r.size(), 19200);
    EXPECT_LT(std::abs(r.mean()), 0.1);
    return std::sqrt((r - r.mean()).square().sum() / (r.size() - 1));
  };
  EXPECT_NEAR(residual_std(c), 2.0, 0.1);
  DepthCamera q;
  q.noise_quadratic = 2e-6;  // 2e-6 * 1000^2 = 2
  EXPECT_NEAR(residual_std(q), 2.0, 0.1);

  DepthCamera drop;
  drop.dropout = 0.3;
  std::mt19937_64 rng(3);
  const DepthFrame frame = capture(drop, scene, 0, rng);
  const double missing = frame.depth.array().isNaN().cast<double>().mean();
  EXPECT_NEAR(missing, 0.3, 0.02);
  EXPECT_EQ(frame.points.rows(), 19200 - frame.depth.array().isNaN().count());

  c.dropout = 0.1;
  std::mt19937_64 a(9), b(9), other(10);
  const DepthFrame fa = capture(c, scene, 0, a), fb = capture(c, scene, 0, b), fo = capture(c, scene, 0, other);
  EXPECT_TRUE(same_frame(fa, fb));
  EXPECT_FALSE(same_frame(fa, fo));
}

TEST(DepthCamera, RangesAndCameraInsideASolid) {
  DepthCamera c;
  const std::vector<Obstacle> scene{wall(c, 1000)};
  std::mt19937_64 rng(1);
  c.max_range = 900;
  EXPECT_EQ(capture(c, scene, 0, rng).points.rows(), 0);
  c.min_range = 1100;
  c.max_range = INFINITY;
  EXPECT_EQ(capture(c, scene, 0, rng).points.rows(), 0);
  c.min_range = 900;
  c.max_range = 1100;
  EXPECT_EQ(capture(c, scene, 0, rng).points.rows(), 19200);
  const DepthCamera inside;
  const DepthFrame f = capture(inside, {obstacle(Sphere{Vector3d::Zero(), 50})}, 0, rng);
  EXPECT_EQ(f.points.rows(), 0);
  EXPECT_TRUE(f.depth.array().isNaN().all());
}

TEST(DepthCamera, SphereOccludesTheWallAndMoves) {
  DepthCamera c;  // at the origin, looking along +x
  c.latency = 0.05;
  const double f = focal_length(c);
  std::mt19937_64 rng(1);
  // Moving at -100 / s along x, the sphere is at x = 500 at t = 2.
  Obstacle ball = obstacle(Sphere{Vector3d(700, 0, 0), 100});
  ball.velocity = Vector3d(-100, 0, 0);
  const DepthFrame frame = capture(c, {wall(c, 1000), ball}, 2.0, rng);
  EXPECT_EQ(frame.time, 2.0);
  EXPECT_DOUBLE_EQ(available_at(c, frame), 2.05);
  int expected_on_sphere = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      // The ray in the camera frame (x right = -y, y down = -z, z = +x), independently of pixel_ray.
      const Vector3d d = Vector3d(f, -(u + 0.5 - 80), -(v + 0.5 - 60)).normalized();
      const double t = sphere_root(Vector3d(500, 0, 0), 100, d);
      if (std::isfinite(t)) {
        ++expected_on_sphere;
        EXPECT_NEAR(frame.depth(v, u), t * d.x(), 1e-9) << v << " " << u;
      } else {
        EXPECT_NEAR(frame.depth(v, u), 1000, 1e-9) << v << " " << u;
      }
    }
  }
  EXPECT_GT(expected_on_sphere, 100);
  EXPECT_NEAR(frame.depth(59, 79), 400, 1);  // the pixels through the centre see its near side
}

TEST(DepthCamera, CapsuleOccluderIsSeen) {
  DepthCamera c;
  std::mt19937_64 rng(1);
  // A horizontal bar across the image at x = 300 (a robot link).
  const std::vector<Capsule> link{{Vector3d(300, -2000, 0), Vector3d(300, 2000, 0), 20}};
  const DepthFrame frame = capture(c, {wall(c, 1000)}, 0, rng, link);
  const Vector3d d = pixel_ray(c, 80.5, 60.5);
  // In the x-z plane the bar is a disc of radius 20 about (300, 0).
  const double a = d.x() * d.x() + d.z() * d.z(), b = 300 * d.x(), disc = b * b - a * (300 * 300 - 400);
  EXPECT_NEAR(frame.depth(60, 80), (b - std::sqrt(disc)) / a * d.x(), 1e-9);
  EXPECT_NEAR(frame.depth(0, 80), 1000, 1e-9);
  const std::vector<Capsule> bad{{Vector3d::Zero(), Vector3d::UnitX(), -1}};
  EXPECT_THROW((void)capture(c, {}, 0, rng, bad), InvalidArgument);
}

TEST(DepthCamera, ValidateNamesTheField) {
  const std::vector<std::pair<std::function<void(DepthCamera&)>, std::string>> cases{
      {[](DepthCamera& c) { c.width = 0; }, "width = 0"},
      {[](DepthCamera& c) { c.height = 5000; }, "height = 5000"},
      {[](DepthCamera& c) { c.fov_x = 0; }, "fov_x"},
      {[](DepthCamera& c) { c.fov_x = M_PI; }, "fov_x"},
      {[](DepthCamera& c) { c.rate = 0; }, "rate = 0"},
      {[](DepthCamera& c) { c.rate = INFINITY; }, "rate = inf"},
      {[](DepthCamera& c) { c.position.x() = NAN; }, "position"},
      {[](DepthCamera& c) { c.look_at = c.position; }, "look_at"},
      {[](DepthCamera& c) { c.up = Vector3d(-2, 0, 0); }, "up = (-2, 0, 0) is parallel"},
      {[](DepthCamera& c) { c.up = Vector3d::Zero(); }, "up"},
      {[](DepthCamera& c) { c.min_range = -1; }, "min_range = -1"},
      {[](DepthCamera& c) { c.min_range = 10, c.max_range = 5; }, "max_range = 5"},
      {[](DepthCamera& c) { c.noise = -1; }, "noise = -1"},
      {[](DepthCamera& c) { c.noise_quadratic = NAN; }, "noise_quadratic"},
      {[](DepthCamera& c) { c.dropout = 1.5; }, "dropout = 1.5"},
      {[](DepthCamera& c) { c.latency = -0.1; }, "latency = -0.1"},
  };
  EXPECT_NO_THROW(validate(DepthCamera{}));
  for (const auto& [mutate, expected] : cases) {
    DepthCamera c;
    mutate(c);
    try {
      validate(c);
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)pixel_ray(c, 0, 0), InvalidArgument) << expected;
  }
}
