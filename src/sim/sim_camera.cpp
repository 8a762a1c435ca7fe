#include "sim/sim_camera.hpp"

#include <cmath>

#include "lspbd/task/sensors.hpp"

namespace lspbd::sim::camera {
using Eigen::Vector3d;

std::vector<perception::Capsule> arm_capsules(const mjModel* m, const mjData* d, const robot::TaskFrame& frame) {
  std::vector<perception::Capsule> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!m->geom_contype[g]) continue;  // the scene's geoms (contype 0) are for the camera to see
    const mjtNum* s = m->geom_size + 3 * g;
    double half = 0, radius = 0;  // along the geom's z, and about it
    switch (m->geom_type[g]) {
      case mjGEOM_CAPSULE:
      case mjGEOM_CYLINDER:
        radius = s[0], half = s[1];
        break;
      case mjGEOM_SPHERE:
        radius = s[0];
        break;
      case mjGEOM_BOX:
        radius = std::hypot(s[0], s[1]), half = s[2];
        break;
      default:  // an ellipsoid or mesh: the sphere of its bounding radius
        radius = m->geom_rbound[g];
        break;
    }
    const Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    const Vector3d z(d->geom_xmat[9 * g + 2], d->geom_xmat[9 * g + 5], d->geom_xmat[9 * g + 8]);
    out.push_back({frame.to_task(c - half * z), frame.to_task(c + half * z), radius / frame.unit});
  }
  return out;
}

SimCameras::SimCameras(const Task& task, const robot::TaskFrame& frame, unsigned seed, bool record) : frame_(frame) {
  feeds_.reserve(task.cameras.size());
  for (size_t k = 0; k < task.cameras.size(); ++k)
    feeds_.emplace_back(task.cameras[k], perception_defaults(task, k), seed + static_cast<unsigned>(k), record);
}

void SimCameras::at(double t, const mjModel* m, const mjData* d, std::vector<Obstacle>& out) {
  const Eigen::Matrix3d R = frame_.pose.linear();
  const perception::RayCast cast = [&](const Vector3d& origin, const Vector3d& dir) {
    const Vector3d p = frame_.to_base(origin), v = R * dir;  // dir is a unit vector: so is v
    int geom = -1;
    const mjtNum hit = mj_ray(m, d, p.data(), v.data(), nullptr, 1, -1, &geom);
    return hit >= 0 ? hit / frame_.unit : INFINITY;
  };
  const auto known = static_cast<std::ptrdiff_t>(out.size());  // the declared ones come first
  for (perception::CameraFeed& f : feeds_) {
    if (t + 1e-12 >= f.next_frame()) f.take_frame(cast, arm_capsules(m, d, frame_), {out.begin(), out.begin() + known});
    f.perceived_at(t, out);
  }
}

}  // namespace lspbd::sim::camera
