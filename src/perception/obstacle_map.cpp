#include "lspbd/perception/obstacle_map.hpp"

#include <algorithm>
#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::perception {
using detail::cat;

namespace {
// Voxel indices in 21 bits each, offset so that negative indices fit: +-2^20 voxels about the origin.
constexpr std::int64_t kOffset = 1 << 20;
constexpr std::uint64_t kMask = (1u << 21) - 1;

std::int64_t index(std::uint64_t key, int axis) noexcept {
  return static_cast<std::int64_t>((key >> (21 * axis)) & kMask) - kOffset;
}
std::uint64_t pack(const std::int64_t (&i)[3]) noexcept {
  std::uint64_t k = 0;
  for (int a = 0; a < 3; ++a) k |= (static_cast<std::uint64_t>(i[a] + kOffset) & kMask) << (21 * a);
  return k;
}
}  // namespace

std::uint64_t ObstacleMap::offset(std::uint64_t k, int dx, int dy, int dz) noexcept {
  return pack({index(k, 0) + dx, index(k, 1) + dy, index(k, 2) + dz});
}

namespace {
double segment_distance(const Capsule& c, const Eigen::Vector3d& p) noexcept {
  const Eigen::Vector3d ab = c.b - c.a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((p - c.a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (c.a + u * ab - p).norm();
}
}  // namespace

ObstacleMap::ObstacleMap(const ObstacleMapParams& p) : p_(p) {
  if (!(std::isfinite(p.voxel) && p.voxel > 0))
    throw InvalidArgument(cat("obstacle map: the voxel edge must be > 0 (task units), got ", p.voxel));
  if (p.cluster_gap < 0 || p.cluster_gap > 4)
    throw InvalidArgument(cat("obstacle map: cluster_gap must be 0 to 4 voxels, got ", p.cluster_gap));
  if (p.min_returns < 1 || p.min_cluster_voxels < 1 || p.min_cluster_returns < 1)
    throw InvalidArgument(
        cat("obstacle map: min_returns, min_cluster_voxels and min_cluster_returns must be >= 1, got ", p.min_returns,
            ", ", p.min_cluster_voxels, " and ", p.min_cluster_returns));
  if (!(p.forget_after >= 0) || !(p.hold >= 0) || !std::isfinite(p.forget_after) || !std::isfinite(p.hold))
    throw InvalidArgument(
        cat("obstacle map: forget_after and hold must be finite and >= 0 s, got ", p.forget_after, " and ", p.hold));
  if (!(p.self_margin >= 0) || !std::isfinite(p.self_margin) || !(p.max_speed >= 0) || !std::isfinite(p.max_speed) ||
      !(p.shadow_depth >= 0) || !std::isfinite(p.shadow_depth))
    throw InvalidArgument(cat("obstacle map: self_margin, max_speed and shadow_depth must be finite and >= 0, got ",
                              p.self_margin, ", ", p.max_speed, " and ", p.shadow_depth));
  if (!(p.velocity_window > 0) || !std::isfinite(p.velocity_window) || !(p.box_memory >= 0) ||
      !std::isfinite(p.box_memory))
    throw InvalidArgument(cat("obstacle map: velocity_window must be finite and > 0 s and box_memory >= 0 s, got ",
                              p.velocity_window, " and ", p.box_memory));
}

std::uint64_t ObstacleMap::key(const Eigen::Vector3d& p) const noexcept {
  std::int64_t i[3];
  for (int a = 0; a < 3; ++a) i[a] = static_cast<std::int64_t>(std::floor(p(a) / p_.voxel));
  return pack(i);
}

Eigen::Vector3d ObstacleMap::centre(std::uint64_t k) const noexcept {
  Eigen::Vector3d c;
  for (int a = 0; a < 3; ++a) c(a) = (static_cast<double>(index(k, a)) + 0.5) * p_.voxel;
  return c;
}

void ObstacleMap::clear() noexcept {
  voxels_.clear();
  tracks_.clear();
  obstacles_.clear();
}

Eigen::Matrix<double, Eigen::Dynamic, 3> ObstacleMap::voxel_centres() const {
  Eigen::Matrix<double, Eigen::Dynamic, 3> c(static_cast<Eigen::Index>(voxels_.size()), 3);
  Eigen::Index i = 0;
  for (const auto& [k, v] : voxels_) c.row(i++) = centre(k).transpose();
  return c;
}

MapUpdate ObstacleMap::update(const DepthFrame& frame, const DepthCamera& camera) {
  MapUpdate u;
  u.returns = frame.points.rows();
  const double reach = static_cast<double>(kOffset - 1) * p_.voxel;
  // The robot's own returns lie on its capsules within the depth noise: three of its std-devs (at the return's
  // range) by default, as a declared obstacle's on its surface. A wider margin hides an obstacle the arm passes close
  // by, just when it matters.
  const auto self_margin = [&](const Eigen::Vector3d& p) {
    if (p_.self_margin > 0) return p_.self_margin;
    const double z = (p - camera.position).norm();
    return 3 * (camera.noise + camera.noise_quadratic * z * z) + 0.1 * p_.voxel;
  };
  // Returns per voxel this frame, the robot's own, the declared obstacles' and those outside the map's index
  // range left out.
  struct Count {
    int n = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  };
  std::unordered_map<std::uint64_t, Count> counts;
  counts.reserve(static_cast<size_t>(frame.points.rows() / 4 + 1));
  for (Eigen::Index i = 0; i < frame.points.rows(); ++i) {
    const Eigen::Vector3d p = frame.points.row(i).transpose();
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() >= reach || !p_.region.contains(p)) {
      ++u.outside_returns;
      continue;
    }
    if (self_.empty() && known_.empty()) {
      Count& c = counts[key(p)];
      ++c.n, c.sum += p;
      continue;
    }
    const double margin = self_margin(p);  // the same noise about a declared obstacle's surface
    bool own = false, known = false;
    for (const Capsule& c : self_) own = own || segment_distance(c, p) <= c.radius + margin;
    for (const Obstacle& o : known_) known = known || (!own && signed_distance(o, p) <= margin);
    if (own || known) {
      ++(own ? u.self_returns : u.known_returns);
      continue;
    }
    Count& c = counts[key(p)];
    ++c.n, c.sum += p;
  }
  // A voxel counts when it and its 26 neighbours hold min_returns returns in this frame: a surface a few
  // pixels across does (at 160 x 120 and 1.3 m a 20 mm voxel holds 2-3 returns), a stray return or a pair
  // of them does not.
  const auto around = [&](std::uint64_t k) {
    int n = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (const auto it = counts.find(offset(k, dx, dy, dz)); it != counts.end()) n += it->second.n;
    return n;
  };
  for (const auto& [k, c] : counts) {
    if (c.n < p_.min_returns && around(k) < p_.min_returns) {
      u.isolated_returns += c.n;
      continue;
    }
    Voxel& v = voxels_[k];
    v.last_seen = frame.time;
    v.seen_free = -1;
    v.sum = c.sum, v.returns = c.n;
  }
  clear_seen_through(frame, camera, u);
  track(find_clusters(camera, frame.time), frame.time, u);
  return u;
}

// A voxel the frame did not see: if the pixels about its centre's (the 3 x 3 its 1.5-pixel footprint
// spans) all see beyond it (or nothing within the range), the view passes through it; after forget_after of
// that it is forgotten. One pixel would do at the voxel's centre only: a voxel on an obstacle's rim has its
// centre beside the obstacle's outline, and its pixel sees the background once the rim's own returns are
// hidden (an arm in front). One behind a nearer return is kept while it
// is hidden (an arm passing in front of an obstacle for seconds must not make it vanish); one outside the
// image or the range, at most `hold` after it was last seen.
void ObstacleMap::clear_seen_through(const DepthFrame& frame, const DepthCamera& camera, MapUpdate& u) {
  const Eigen::Matrix3d axes = camera_axes(camera);
  const double f = focal_length(camera);
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    Voxel& v = it->second;
    if (v.last_seen == frame.time) {
      ++it;
      continue;
    }
    bool through = false, hidden = false;
    if (const auto px = project(camera, axes, f, centre(it->first))) {
      const auto col = static_cast<Eigen::Index>(std::floor((*px)(0))),
                 row = static_cast<Eigen::Index>(std::floor((*px)(1)));
      const double z = (*px)(2);
      if (col >= 0 && row >= 0 && col < frame.depth.cols() && row < frame.depth.rows() && z >= camera.min_range &&
          z <= camera.max_range) {
        through = true;
        for (Eigen::Index r = std::max<Eigen::Index>(row - 1, 0); r <= std::min(row + 1, frame.depth.rows() - 1); ++r)
          for (Eigen::Index c = std::max<Eigen::Index>(col - 1, 0); c <= std::min(col + 1, frame.depth.cols() - 1); ++c)
            if (const double d = frame.depth(r, c); !std::isnan(d) && d <= z + p_.voxel) through = false;
        hidden = !through;
      }
    }
    if (through && v.seen_free < 0) v.seen_free = frame.time;
    if (!through) v.seen_free = -1;
    const bool forget = (v.seen_free >= 0 && frame.time - v.seen_free >= p_.forget_after) ||
                        (!hidden && frame.time - v.last_seen > p_.hold);
    if (forget) {
      it = voxels_.erase(it);
      ++u.cleared;
    } else {
      ++it;
    }
  }
}

}  // namespace lspbd::perception
