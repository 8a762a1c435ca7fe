#include "lspbd/perception/camera_feed.hpp"

#include <algorithm>

namespace lspbd::perception {

CameraFeed::CameraFeed(const DepthCamera& camera, const ObstacleMapParams& params, unsigned seed, bool record)
    : camera_(camera), map_(std::make_unique<ObstacleMapThread>(params, camera)), rng_(seed), record_(record) {
  seen_ = map_->make_target();
}

void CameraFeed::take_frame(const RayCast& cast, std::vector<Capsule> self, std::vector<Obstacle> known) {
  DepthFrame f = capture(camera_, cast, next_, rng_);
  ++stats_.frames;
  stats_.returns += f.points.rows();
  in_flight_.push_back({std::move(f), std::move(self), std::move(known)});
  // The k-th frame's time from k, not by summing periods: no drift over long runs.
  next_ = static_cast<double>(++taken_) / camera_.rate;
}

void CameraFeed::perceived_at(double t, std::vector<Obstacle>& out) {
  constexpr double kEps = 1e-12;  // a frame due at exactly t counts as arrived
  while (!in_flight_.empty() && available_at(camera_, in_flight_.front().frame) <= t + kEps) {
    InFlight& f = in_flight_.front();
    const double time = f.frame.time;
    map_->wait(map_->submit(std::move(f.frame), std::move(f.self), std::move(f.known)));
    in_flight_.pop_front();
    (void)map_->take(seen_);
    if (record_)
      records_.push_back({0, time, time + camera_.latency, seen_.obstacles, map_->voxel_centres(), map_->stats().last});
  }
  extrapolate(seen_, t, out);
  stats_.most_obstacles = std::max(stats_.most_obstacles, static_cast<int>(seen_.obstacles.size()));
}

FeedStats CameraFeed::stats() const {
  FeedStats s = stats_;
  s.update_seconds_max = map_->stats().update_seconds_max;
  return s;
}

std::vector<PerceptionRecord> records_of(const std::vector<CameraFeed>& feeds, double clock_start) {
  std::vector<PerceptionRecord> out;
  for (size_t k = 0; k < feeds.size(); ++k)
    for (PerceptionRecord r : feeds[k].records()) {
      r.camera = static_cast<int>(k), r.time -= clock_start, r.arrived -= clock_start;
      out.push_back(std::move(r));
    }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.arrived < b.arrived; });
  return out;
}

}  // namespace lspbd::perception
