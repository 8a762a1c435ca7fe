#include "lspbd/reproduce/reproduction.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace lspbd {
using Eigen::Index;
using Eigen::VectorXd;

namespace {

// Smallest signed distance from x to the obstacles (+inf: none, or not 3-D), and which obstacle it is (-1).
std::pair<double, int> nearest_distance(const VectorXd& x, const std::vector<Obstacle>& obstacles) {
  std::pair<double, int> d{std::numeric_limits<double>::infinity(), -1};
  if (x.size() != 3) return d;
  const Eigen::Vector3d p = x;
  for (size_t k = 0; k < obstacles.size(); ++k)
    if (const double s = signed_distance(obstacles[k], p); s < d.first) d = {s, static_cast<int>(k)};
  return d;
}

// The run and its record. moving == nullptr: the plain open-loop step() (reproduce()'s motion, unchanged);
// else each cycle's input carries the moving obstacles at the step's start, or, with a feed, what the feed
// gives (the clearance is still measured against the moving ones: the truth).
Reproduction run(const MotionModel& model, const Eigen::Ref<const VectorXd>& start, const ReproductionOptions& options,
                 const std::vector<Obstacle>* moving, const ObstacleFeed* feed = nullptr) {
  MotionGenerator gen(model, options);
  const std::vector<Obstacle>& fixed = options.obstacles;
  GeneratorInput in;
  std::vector<Obstacle> truth_now;
  std::vector<Obstacle>& measured = feed ? truth_now : in.obstacles;
  GeneratorOutput out = gen.make_output();
  gen.reset(start);
  const Index n = model.dim();
  std::vector<double> t, x, v, a;
  {  // room for a run to t_max (capped): growing a record by doubling copied it and faulted its pages anew
    const double steps = std::ceil(gen.options().t_max / gen.options().dt) + 2;
    const auto rows = static_cast<size_t>(steps < 1e5 ? std::max(steps, 1.0) : 1e5);  // NaN, inf: the cap
    t.reserve(rows);
    for (auto* c : {&x, &v, &a}) c->reserve(rows * static_cast<size_t>(n));
  }
  Reproduction r;
  auto record = [&] {
    t.push_back(gen.time());
    x.insert(x.end(), gen.position().data(), gen.position().data() + n);
    v.insert(v.end(), gen.velocity().data(), gen.velocity().data() + n);
    a.insert(a.end(), gen.acceleration().data(), gen.acceleration().data() + n);
    if (moving) obstacles_at(*moving, gen.time(), measured);  // where they are now, for this record and the next step
    const auto [d, k] = nearest_distance(gen.position(), moving ? measured : fixed);
    if (d < r.clearance) r.clearance = d, r.clearance_obstacle = k, r.clearance_time = gen.time();
  };
  record();
  while (gen.status() == Status::Running) {
    if (feed) (*feed)(gen.time(), in.obstacles);
    if (moving && !in.obstacles.empty())
      gen.step(in, out);
    else
      gen.step();
    record();
    r.max_speed = std::max(r.max_speed, gen.velocity().norm());
    r.max_acceleration = std::max(r.max_acceleration, gen.acceleration().norm());
    r.entered_velocity_field = r.entered_velocity_field || gen.velocity_field().active();
    r.barrier_steps += gen.barrier() != Barrier::Clear;
  }
  const auto rows = static_cast<Index>(t.size());
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  r.trajectory.t = Eigen::Map<const VectorXd>(t.data(), rows);
  r.trajectory.x = Eigen::Map<const RowMajor>(x.data(), rows, n);
  r.trajectory.xdot = Eigen::Map<const RowMajor>(v.data(), rows, n);
  r.trajectory.xddot = Eigen::Map<const RowMajor>(a.data(), rows, n);
  if (r.clearance_obstacle >= 0)
    r.nearest_obstacle = (moving ? *moving : fixed)[static_cast<size_t>(r.clearance_obstacle)].name;
  r.status = gen.status();
  r.fault_reason = gen.fault_reason();
  r.final_error = gen.error();
  r.steps = gen.steps();
  return r;
}

}  // namespace

Reproduction reproduce(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                       const ReproductionOptions& options) {
  return run(model, start, options, nullptr);
}

Reproduction reproduce_among(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                             const ReproductionOptions& options, const std::vector<Obstacle>& obstacles) {
  ReproductionOptions o = options;
  o.obstacles = obstacles;  // their poses at t = 0: reset() refuses a start inside one, resolve() a goal
  for (Obstacle& ob : o.obstacles) ob.velocity.setZero();
  return run(model, start, o, &obstacles);
}

Reproduction reproduce_fed(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                           const ReproductionOptions& options, const std::vector<Obstacle>& truth,
                           const ObstacleFeed& feed) {
  return run(model, start, options, &truth, &feed);
}

nlohmann::json summary_json(const Reproduction& r, double tool_radius) {
  const Index m = r.trajectory.t.size();
  nlohmann::json j = {{"status", to_string(r.status)},
                      {"final_error", r.final_error},
                      {"steps", r.steps},
                      {"duration", m ? r.trajectory.t(m - 1) : 0.0},
                      {"max_speed", r.max_speed},
                      {"max_acceleration", r.max_acceleration},
                      {"entered_velocity_field", r.entered_velocity_field},
                      {"fault_reason", r.fault_reason}};
  if (std::isfinite(r.clearance)) {
    j["clearance"] = r.clearance;
    j["min_clearance"] = r.clearance - tool_radius;
    j["min_clearance_time"] = r.clearance_time;
    j["nearest_obstacle"] = r.nearest_obstacle;
    j["collided"] = r.clearance - tool_radius < 0;
    j["barrier_steps"] = r.barrier_steps;
  }
  return j;
}

}  // namespace lspbd
