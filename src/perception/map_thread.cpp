#include "lspbd/perception/map_thread.hpp"

#include <algorithm>
#include <chrono>

namespace lspbd::perception {

void extrapolate(const Perceived& seen, double t, std::vector<Obstacle>& out) noexcept {
  const double dt = t - seen.time;
  for (const Obstacle& o : seen.obstacles) {
    try {
      out.push_back(o);  // grows only past the capacity: an obstacle is never left out
    } catch (...) {
      return;
    }
    std::visit([&](auto& s) { s.center += o.velocity * dt; }, out.back().shape);
  }
}

ObstacleMapThread::ObstacleMapThread(const ObstacleMapParams& params, const DepthCamera& camera, size_t capacity)
    : map_(params), camera_(camera), capacity_(capacity) {
  validate(camera);
  published_.obstacles.reserve(capacity_);
  thread_ = std::thread([this] { run(); });
}

ObstacleMapThread::~ObstacleMapThread() {
  {
    const std::lock_guard lock(jobs_m_);
    stop_ = true;
  }
  jobs_cv_.notify_all();
  thread_.join();
}

long ObstacleMapThread::submit(DepthFrame frame, std::vector<Capsule> self, std::vector<Obstacle> known) {
  long number = 0;
  {
    const std::lock_guard lock(jobs_m_);
    number = next_++;
    if (job_) {  // the map has not started on it: the newer frame replaces it
      ++stats_.dropped;
      done_ = std::max(done_, job_->number);
    }
    job_ = Job{number, std::move(frame), std::move(self), std::move(known)};
    ++stats_.submitted;
  }
  jobs_cv_.notify_one();
  done_cv_.notify_all();
  return number;
}

void ObstacleMapThread::run() {
  std::vector<Obstacle> obstacles;
  for (;;) {
    Job job;
    {
      std::unique_lock lock(jobs_m_);
      jobs_cv_.wait(lock, [&] { return stop_ || job_.has_value(); });
      if (stop_) return;
      job = std::move(*job_);
      job_.reset();
    }
    const auto t0 = std::chrono::steady_clock::now();
    map_.set_self(std::move(job.self));
    map_.set_known(std::move(job.known));
    MapUpdate u;
    try {
      u = map_.update(job.frame, camera_);
    } catch (...) {  // a frame the map refuses (its checks throw) is dropped, not fatal to the thread
      const std::lock_guard lock(jobs_m_);
      ++stats_.dropped;
      done_ = job.number;
      done_cv_.notify_all();
      continue;
    }
    Eigen::Matrix<double, Eigen::Dynamic, 3> voxels = map_.voxel_centres();
    {
      const std::lock_guard lock(out_m_);
      published_.frame = job.number;
      published_.time = job.frame.time;
      published_.obstacles = map_.obstacles();
      voxels_.swap(voxels);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    {
      const std::lock_guard lock(jobs_m_);
      ++stats_.updated;
      stats_.update_seconds = seconds;
      stats_.update_seconds_max = std::max(stats_.update_seconds_max, seconds);
      stats_.last = u;
      done_ = job.number;
    }
    done_cv_.notify_all();
  }
}

bool ObstacleMapThread::take(Perceived& out) noexcept {
  std::unique_lock lock(out_m_, std::try_to_lock);
  if (!lock.owns_lock() || published_.frame <= out.frame) return false;
  try {
    // Grows only past the capacity (more obstacles than ever before): an obstacle is never left out.
    if (out.obstacles.capacity() < std::max(capacity_, published_.obstacles.size()))
      out.obstacles.reserve(std::max(capacity_, 2 * published_.obstacles.size()));
    out.obstacles.assign(published_.obstacles.begin(), published_.obstacles.end());
  } catch (...) {  // only the reserve can throw (out of memory): keep what it had
    return false;
  }
  out.frame = published_.frame;
  out.time = published_.time;
  return true;
}

Perceived ObstacleMapThread::make_target() const {
  Perceived p;
  p.obstacles.reserve(capacity_);
  return p;
}

void ObstacleMapThread::wait(long frame) {
  std::unique_lock lock(jobs_m_);
  done_cv_.wait(lock, [&] { return done_ >= frame || stop_; });
}

Eigen::Matrix<double, Eigen::Dynamic, 3> ObstacleMapThread::voxel_centres() {
  const std::lock_guard lock(out_m_);
  return voxels_;
}

MapThreadStats ObstacleMapThread::stats() {
  const std::lock_guard lock(jobs_m_);
  return stats_;
}

}  // namespace lspbd::perception
