// ObstacleMap's clusters: occupied voxels at most cluster_gap empty voxels apart, each one box, tracked from
// frame to frame.
#include <algorithm>
#include <cmath>

#include "lspbd/perception/obstacle_map.hpp"

namespace lspbd::perception {

namespace {
// How far the ray from c along the unit d runs inside the region (slab method), or `fallback` when the region
// is unbounded along it.
double shadow_length(const Boundary& region, const Eigen::Vector3d& c, const Eigen::Vector3d& d, double fallback) {
  double exit = INFINITY;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d(i)) < 1e-12) continue;
    const double bound = d(i) > 0 ? region.max(i) : region.min(i);
    if (std::abs(bound) >= 1e299) continue;
    exit = std::min(exit, (bound - c(i)) / d(i));
  }
  return std::isfinite(exit) ? std::max(exit, 0.0) : fallback;
}

// The least-squares slope of the centres over their times (zero with fewer than two).
Eigen::Vector3d slope(const std::vector<std::pair<double, Eigen::Vector3d>>& h) {
  if (h.size() < 2) return Eigen::Vector3d::Zero();
  double tm = 0;
  Eigen::Vector3d cm = Eigen::Vector3d::Zero();
  for (const auto& [t, c] : h) tm += t, cm += c;
  tm /= static_cast<double>(h.size()), cm /= static_cast<double>(h.size());
  double stt = 0;
  Eigen::Vector3d stc = Eigen::Vector3d::Zero();
  for (const auto& [t, c] : h) stt += (t - tm) * (t - tm), stc += (t - tm) * (c - cm);
  return stt > 0 ? Eigen::Vector3d(stc / stt) : Eigen::Vector3d::Zero();
}
}  // namespace

void ObstacleMap::cluster(const DepthCamera& camera, double time, MapUpdate& u) {
  std::unordered_map<std::uint64_t, int> label;
  label.reserve(voxels_.size());
  std::vector<std::uint64_t> stack;
  std::vector<Track> tracks;
  std::vector<Obstacle> out;
  for (const auto& [seed, v] : voxels_) {
    if (label.count(seed)) continue;
    // One component by depth-first search over the neighbours within 1 + cluster_gap voxels.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo, sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d seen_sum = Eigen::Vector3d::Zero();
    long seen = 0;
    int n = 0;
    stack.assign(1, seed);
    label[seed] = 1;
    while (!stack.empty()) {
      const std::uint64_t k = stack.back();
      stack.pop_back();
      const Eigen::Vector3d c = centre(k);
      lo = lo.cwiseMin(c), hi = hi.cwiseMax(c), sum += c, ++n;
      if (const Voxel& vx = voxels_.at(k); vx.last_seen == time) seen_sum += vx.sum, seen += vx.returns;
      const int r = 1 + p_.cluster_gap;
      for (int dx = -r; dx <= r; ++dx)
        for (int dy = -r; dy <= r; ++dy)
          for (int dz = -r; dz <= r; ++dz) {
            const std::uint64_t m = offset(k, dx, dy, dz);
            if ((dx || dy || dz) && voxels_.count(m) && !label.count(m)) label[m] = 1, stack.push_back(m);
          }
    }
    if (n < p_.min_cluster_voxels) continue;
    lo.array() -= 0.5 * p_.voxel, hi.array() += 0.5 * p_.voxel;
    // The camera sees the near side only, and what lies behind it is unknown: the box takes in its shadow,
    // along the view to the region's far side (a post seen from above reaches down to the table; a ball seen
    // from the side becomes a beam). In an unbounded region, half the visible width (a ball's half-shell
    // becomes the ball's own depth).
    const Eigen::Vector3d centroid = sum / n, view = (centroid - camera.position).normalized();
    const Eigen::Vector3d shift = view * shadow_length(p_.region, centroid, view, 0.5 * (hi - lo).maxCoeff());
    lo = lo.cwiseMin(lo + shift), hi = hi.cwiseMax(hi + shift);
    // The track it continues: the nearest last-frame cluster within the reach of max_speed. Its centre is the
    // mean of this frame's returns in it (the voxels' own centres move in voxel steps).
    const Eigen::Vector3d at = seen > 0 ? Eigen::Vector3d(seen_sum / static_cast<double>(seen)) : centroid;
    Track t;
    double best = INFINITY;
    Track* prev = nullptr;
    for (Track& old : tracks_) {
      const auto& [t_old, c_old] = old.history.back();
      const double dt = time - t_old;
      const double gate = (p_.max_speed > 0 ? p_.max_speed * dt : 20 * p_.voxel) + 2 * p_.voxel;
      if (const double d = (c_old - at).norm(); old.id > 0 && dt > 0 && d <= gate && d < best) best = d, prev = &old;
    }
    // A new cluster needs min_cluster_returns in this frame (stray returns that happen to neighbour each other
    // make a few voxels of one return each); a tracked one is kept while its voxels are (occluded, held).
    if (!prev && seen < p_.min_cluster_returns) continue;
    if (prev) {
      t.id = prev->id;
      prev->id = -prev->id;  // taken: one cluster continues each track
      for (const auto& h : prev->history)
        if (time - h.first <= p_.velocity_window) t.history.push_back(h);
    } else {
      t.id = next_id_++;
    }
    t.history.emplace_back(time, at);
    t.velocity = slope(t.history);
    tracks.push_back(t);
    Obstacle o;
    o.name = "seen " + std::to_string(t.id);
    o.shape = Cuboid{0.5 * (lo + hi), hi - lo, Eigen::Matrix3d::Identity()};
    o.velocity = t.velocity;
    out.push_back(std::move(o));
  }
  tracks_ = std::move(tracks);
  obstacles_ = std::move(out);
  u.clusters = static_cast<int>(obstacles_.size());
}

}  // namespace lspbd::perception
