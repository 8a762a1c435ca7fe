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
template <class Samples>
Eigen::Vector3d slope(const Samples& h) {
  if (h.size() < 2) return Eigen::Vector3d::Zero();
  double tm = 0;
  Eigen::Vector3d cm = Eigen::Vector3d::Zero();
  for (const auto& s : h) tm += s.time, cm += s.centre;
  tm /= static_cast<double>(h.size()), cm /= static_cast<double>(h.size());
  double stt = 0;
  Eigen::Vector3d stc = Eigen::Vector3d::Zero();
  for (const auto& s : h) stt += (s.time - tm) * (s.time - tm), stc += (s.time - tm) * (s.centre - cm);
  return stt > 0 ? Eigen::Vector3d(stc / stt) : Eigen::Vector3d::Zero();
}
// A track's velocity: the least-squares slope of its centres over velocity_window, once the track spans half
// the window (a new cluster's centre moves while the map fills in its voxels: two frames' difference would
// send the modulation off at hundreds of mm/s), and only when it moved the centre half a voxel over that
// span (below, it is the returns' own jitter: a box at rest drifting at a few mm/s would pull the reference).
template <class Samples, class Params>
Eigen::Vector3d track_velocity(const Samples& history, double time, const Params& p) {
  Samples recent;
  for (const auto& h : history)
    if (time - h.time <= p.velocity_window) recent.push_back(h);
  const double span = recent.size() >= 2 ? recent.back().time - recent.front().time : 0.0;
  const Eigen::Vector3d v = span >= 0.5 * p.velocity_window ? slope(recent) : Eigen::Vector3d::Zero();
  return v.norm() * span >= 0.5 * p.voxel ? v : Eigen::Vector3d::Zero();
}
}  // namespace

std::vector<ObstacleMap::Found> ObstacleMap::find_clusters(const DepthCamera& camera, double time) {
  std::vector<Found> found;
  // The boxes are aligned with the camera's axes (lo, hi in that frame): the shadow runs along the view, and
  // a box along the task's axes about an oblique shadow would be a cube about a beam.
  box_axes_ = camera_axes(camera);
  const Eigen::Vector3d pad = 0.5 * p_.voxel * box_axes_.cwiseAbs().colwise().sum().transpose();  // a voxel's half
  std::unordered_map<std::uint64_t, int> label;
  label.reserve(voxels_.size());
  std::vector<std::uint64_t> stack;
  for (const auto& [seed, v] : voxels_) {
    if (label.count(seed)) continue;
    // One component by depth-first search over the neighbours within 1 + cluster_gap voxels.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo, sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d seen_sum = Eigen::Vector3d::Zero();
    long seen = 0;
    int n = 0;
    stack.assign(1, seed);
    label[seed] = 1;
    const int r = 1 + p_.cluster_gap;
    while (!stack.empty()) {
      const std::uint64_t k = stack.back();
      stack.pop_back();
      const Eigen::Vector3d c = centre(k), cb = box_axes_.transpose() * c;
      lo = lo.cwiseMin(cb), hi = hi.cwiseMax(cb), sum += c, ++n;
      if (const Voxel& vx = voxels_.at(k); vx.last_seen == time) seen_sum += vx.sum, seen += vx.returns;
      for (int dx = -r; dx <= r; ++dx)
        for (int dy = -r; dy <= r; ++dy)
          for (int dz = -r; dz <= r; ++dz) {
            const std::uint64_t m = offset(k, dx, dy, dz);
            if ((dx || dy || dz) && voxels_.count(m) && !label.count(m)) label[m] = 1, stack.push_back(m);
          }
    }
    if (n < p_.min_cluster_voxels) continue;
    lo -= pad, hi += pad;
    // The camera sees the near side only, and what lies behind it is unknown: the box takes in its shadow,
    // along the view to the region's far side (a post seen from above reaches down to the table; a ball seen
    // from the side becomes a beam). In an unbounded region, half the visible width (a ball's half-shell
    // becomes the ball's own depth).
    const Eigen::Vector3d centroid = sum / n, view = (centroid - camera.position).normalized();
    double depth = shadow_length(p_.region, centroid, view, 0.5 * (hi - lo).maxCoeff());
    if (p_.shadow_depth > 0) depth = std::min(depth, p_.shadow_depth);
    const Eigen::Vector3d shift = box_axes_.transpose() * (view * depth);
    lo = lo.cwiseMin(lo + shift), hi = hi.cwiseMax(hi + shift);
    // Its centre: the mean of this frame's returns in it (the voxels' own centres move in voxel steps).
    found.push_back({lo, hi, seen > 0 ? Eigen::Vector3d(seen_sum / static_cast<double>(seen)) : centroid, seen});
  }
  // Clusters whose boxes overlap are one obstacle seen in parts (a box's top and its side, apart by more than
  // the gap, each with its shadow): merged, they make one box and one track, instead of a part that comes and
  // goes as its returns cross min_cluster_returns.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t a = 0; a < found.size() && !merged; ++a)
      for (size_t b = a + 1; b < found.size() && !merged; ++b)
        if ((found[a].lo.array() <= found[b].hi.array()).all() && (found[b].lo.array() <= found[a].hi.array()).all()) {
          Found& f = found[a];
          const Found& g = found[b];
          const double wa = static_cast<double>(std::max(f.seen, 1L)), wb = static_cast<double>(std::max(g.seen, 1L));
          f.at = (wa * f.at + wb * g.at) / (wa + wb);
          f.lo = f.lo.cwiseMin(g.lo), f.hi = f.hi.cwiseMax(g.hi), f.seen += g.seen;
          found.erase(found.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  return found;
}

// Each cluster continues the track whose last centre is nearest, pairs taken nearest first (one track per
// cluster), within the gate: 2 voxels plus max_speed over the frame's time (default 5 voxels a frame). A new
// cluster needs min_cluster_returns in this frame (stray returns that happen to neighbour each other make a
// few voxels of one return each); a tracked one is kept while its voxels are (occluded, held).
void ObstacleMap::track(const std::vector<Found>& found, double time, MapUpdate& u) {
  struct Pair {
    double d;
    size_t cluster, track;
  };
  std::vector<Pair> pairs;
  for (size_t c = 0; c < found.size(); ++c)
    for (size_t k = 0; k < tracks_.size(); ++k) {
      const Sample& last = tracks_[k].history.back();
      const double dt = time - last.time;
      const double gate = 2 * p_.voxel + (p_.max_speed > 0 ? p_.max_speed * dt : 5 * p_.voxel);
      if (const double d = (last.centre - found[c].at).norm(); dt > 0 && d <= gate) pairs.push_back({d, c, k});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> of(found.size(), -1);
  std::vector<bool> taken(tracks_.size(), false);
  for (const Pair& p : pairs)
    if (of[p.cluster] < 0 && !taken[p.track]) of[p.cluster] = static_cast<int>(p.track), taken[p.track] = true;
  std::vector<Track> tracks;
  std::vector<Obstacle> out;
  for (size_t c = 0; c < found.size(); ++c) {
    const Found& f = found[c];
    if (of[c] < 0 && f.seen < p_.min_cluster_returns) continue;
    Track t;
    if (of[c] >= 0) {
      const Track& prev = tracks_[static_cast<size_t>(of[c])];
      t.id = prev.id;
      for (const Sample& h : prev.history)
        if (time - h.time <= std::max(p_.velocity_window, p_.box_memory)) t.history.push_back(h);
    } else {
      t.id = next_id_++;
    }
    t.history.push_back({time, f.at, f.lo, f.hi});
    t.velocity = track_velocity(t.history, time, p_);
    Eigen::Vector3d lo = f.lo, hi = f.hi;
    for (const Sample& h : t.history)
      if (time - h.time <= p_.box_memory) {
        const Eigen::Vector3d moved = box_axes_.transpose() * (t.velocity * (time - h.time));
        lo = lo.cwiseMin(h.lo + moved), hi = hi.cwiseMax(h.hi + moved);
      }
    Obstacle o;
    o.name = "seen " + std::to_string(t.id);
    o.shape = Cuboid{box_axes_ * (0.5 * (lo + hi)), hi - lo, box_axes_};
    o.velocity = t.velocity;
    out.push_back(std::move(o));
    tracks.push_back(std::move(t));
  }
  tracks_ = std::move(tracks);
  obstacles_ = std::move(out);
  u.clusters = static_cast<int>(obstacles_.size());
}

}  // namespace lspbd::perception
