#pragma once
// A simulated depth camera: a pinhole that ray-casts the task's obstacle solids exactly (analytic ray-solid
// intersections), with the noise, dropout, range and latency of a real sensor, so that perception code can be
// tested against a scene whose truth is known.
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "lspbd/core/geometry.hpp"

namespace lspbd::perception {

//! A depth camera (pinhole, square pixels, principal point at the image centre), in the task frame and its
//! units. The camera frame is x right, y down (image rows), z along the view (the optical axis).
struct DepthCamera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at = Eigen::Vector3d::UnitX();  //!< a point on the optical axis
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       //!< the image's up direction (not parallel to the view)
  int width = 160, height = 120;                       //!< pixels
  double fov_x = 1.5184;                               //!< rad, horizontal field of view (87 deg, a RealSense D435)
  double rate = 30;                                    //!< Hz, frames per second
  double min_range = 0, max_range = INFINITY;          //!< task units, on the depth; returns outside are missing
  double noise = 0;            //!< task units: the depth noise's std-dev independent of the depth
  double noise_quadratic = 0;  //!< per task unit: std-dev = noise + noise_quadratic * z^2 (structured light)
  double dropout = 0;          //!< probability that a pixel with a return has none
  double latency = 0;          //!< s: a frame taken at t is available at t + latency
};

//! Throws InvalidArgument naming the field and its value unless: 1 <= width, height <= 4096; 0 < fov_x < pi;
//! rate > 0 finite; position, look_at finite and distinct; up finite and not parallel to the view;
//! 0 <= min_range < max_range (max_range may be +inf); noise, noise_quadratic >= 0 finite; 0 <= dropout <= 1;
//! latency >= 0 finite.
void validate(const DepthCamera& camera);

//! The camera's axes in the task frame (columns: x right, y down, z along the view). Validates the camera.
[[nodiscard]] Eigen::Matrix3d camera_axes(const DepthCamera& camera);
//! The focal length in pixels: (width / 2) / tan(fov_x / 2). Validates the camera.
[[nodiscard]] double focal_length(const DepthCamera& camera);

//! One frame. `depth` (height x width, row v, column u) holds the depth along the optical axis (the camera
//! frame's z), NaN where there is no return; `points` holds the returns in the task frame, one row each, in
//! row-major pixel order.
struct DepthFrame {
  double time = 0;  //!< s: when the frame was taken (the scene's time)
  Eigen::MatrixXd depth;
  Eigen::Matrix<double, Eigen::Dynamic, 3> points;
};

//! When a frame taken at `frame.time` can be used: frame.time + camera.latency.
[[nodiscard]] inline double available_at(const DepthCamera& camera, const DepthFrame& frame) noexcept {
  return frame.time + camera.latency;
}

//! The unit ray direction (task frame) through image point (u, v): u along the columns, v along the rows, in
//! pixels from the image's top-left corner (pixel (i, j)'s centre is at u = i + 0.5, v = j + 0.5). Validates.
[[nodiscard]] Eigen::Vector3d pixel_ray(const DepthCamera& camera, double u, double v);

//! The inverse of pixel_ray: the image point (u, v) of the task-frame point p and its depth z (the camera
//! frame's), for axes = camera_axes(camera) and f = focal_length(camera) computed once; empty when p is not
//! in front of the camera (z <= 0). Allocates nothing, throws nothing.
[[nodiscard]] std::optional<Eigen::Vector3d> project(const DepthCamera& camera, const Eigen::Matrix3d& axes, double f,
                                                     const Eigen::Vector3d& p) noexcept;

//! A solid capsule: the points within `radius` of the segment a-b (e.g. a robot link, which the camera sees).
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0;
};

//! Distance along the ray (origin, unit direction dir) to its first point in the solid, +inf if none (0 when
//! the origin is in the solid or on its surface). Exact: a quadratic for the sphere, the slab method in the
//! box's own frame, the side's quadratic and the two cap discs for the capped cylinder, the side's quadratic
//! and the two end spheres for the capsule.
[[nodiscard]] double ray_hit(const Sphere& s, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) noexcept;
[[nodiscard]] double ray_hit(const Cuboid& b, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) noexcept;
[[nodiscard]] double ray_hit(const Cylinder& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) noexcept;
[[nodiscard]] double ray_hit(const Capsule& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) noexcept;
[[nodiscard]] double ray_hit(const Obstacle& o, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) noexcept;

//! Ray-casts `scene` (each obstacle where it is at `time`, as obstacles_at() moves it) and `occluders` from
//! the camera, one ray through each pixel's centre. A return needs a depth z > 0 within [min_range,
//! max_range] after the noise: a camera inside a solid sees nothing there. The noise is Gaussian on the depth
//! with std-dev noise + noise_quadratic * z^2 (z the true depth), the point moving along its ray; dropout
//! removes a return with that probability. Both are drawn from `rng` with a fixed, portable recipe, so a seed
//! reproduces a frame. Throws InvalidArgument for an invalid camera or occluder.
[[nodiscard]] DepthFrame capture(const DepthCamera& camera, const std::vector<Obstacle>& scene, double time,
                                 std::mt19937_64& rng, const std::vector<Capsule>& occluders = {});

//! The distance along the ray (origin, unit direction, task frame) to the first surface it meets, +inf if none.
using RayCast = std::function<double(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir)>;
//! The exact ray cast of `solids` (where they are: not moved) and `occluders` (both copied into it), for
//! capture().
[[nodiscard]] RayCast solids_cast(const std::vector<Obstacle>& solids, const std::vector<Capsule>& occluders = {});
//! The same camera model over any scene `hit` casts (a physics engine's, say): one ray per pixel's centre, in
//! row-major order, then the noise, dropout and range of capture() above, drawn alike from `rng`.
[[nodiscard]] DepthFrame capture(const DepthCamera& camera, const RayCast& hit, double time, std::mt19937_64& rng);

}  // namespace lspbd::perception
