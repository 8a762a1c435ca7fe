#include "lspbd/benchmark/lasa.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "benchmark/detail/lasa_grid.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---- protocol ----

bool is_multi_pattern(const std::string& shape) { return shape.rfind("Multi_Models", 0) == 0; }

std::vector<std::string> lasa_shapes_in(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(cat(dir.string(), ": not a directory (give the folder with the LASA .mat files)"));
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mat") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError(cat(dir.string(), ": no .mat files (is this a copy of the LASA dataset?)"));
  return names;
}


LasaShape load_lasa_shape(const std::filesystem::path& dir, const std::string& name, const LasaProtocol& p) {
  const std::filesystem::path file = dir / (name + ".mat");
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    std::string known;
    try {
      for (const auto& s : lasa_shapes_in(dir)) known += (known.empty() ? "" : ", ") + s;
    } catch (const InputError&) {
      known = "none";
    }
    throw InputError(cat(file.string(), ": no such shape file (shapes in ", dir.string(), ": ", known, ")"));
  }
  const Demonstrations all = read_lasa_mat(file);
  if (p.subsample < 1) throw InvalidArgument(cat("LASA protocol: subsample must be >= 1, got ", p.subsample));
  LasaShape s;
  s.name = name;
  s.train.names = s.test.names = all.names;
  auto take = [&](const std::vector<int>& idx, Demonstrations& into) {
    for (int i : idx) {
      if (i < 0 || i >= static_cast<int>(all.demos.size()))
        throw InputError(
            cat(file.string(), ": the protocol needs demo ", i + 1, " but the file has ", all.demos.size()));
      into.demos.push_back(downsample(all.demos[static_cast<size_t>(i)], p.subsample));
    }
  };
  take(p.train, s.train);
  take(p.test, s.test);
  VectorXd goal = VectorXd::Zero(all.dim());
  for (const auto& d : all.demos) goal += d.x.row(d.samples() - 1).transpose();
  s.goal = goal / static_cast<double>(all.demos.size());
  for (const auto& d : s.train.demos) s.start_distance += (d.x.row(0).transpose() - s.goal).norm();
  s.start_distance /= static_cast<double>(s.train.demos.size());
  s.train.validate();
  s.test.validate();
  return s;
}

Rollout lasa_rollout(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                     const Eigen::Ref<const VectorXd>& start_velocity, const VelocityFieldParams& field,
                     const LasaProtocol& p, int fixed_steps, double dt) {
  const int steps = fixed_steps > 0 ? fixed_steps : p.max_steps;
  ReproductionOptions o;
  o.dt = fixed_steps > 0 && dt > 0 ? dt : p.dt;
  o.t_max = (steps + 1) * *o.dt;
  o.tol = 1e-12;  // the protocol's stop rule decides, not a tolerance
  o.pace.enabled = false;  // the protocol integrates the model as it is
  o.velocity_field = field;
  o.stall_speed = 1e-300;
  o.stall_time = 1e9;
  o.divergence_radius = 1e12;
  MotionGenerator gen(model, o);
  if (model.type() == ModelType::SecondOrderDs)
    gen.reset(start, start_velocity);
  else
    gen.reset(start);
  std::vector<VectorXd> xs{gen.position()};
  Rollout r;
  int slow = 0;
  for (int k = 0; k < steps; ++k) {
    const Status st = gen.step();
    xs.push_back(gen.position());
    if (fixed_steps <= 0) {
      // At rest: slow, and (second order) not accelerating out of it. A second-order motion passes through
      // zero speed where it turns back; it is at rest only if its speed cannot leave the threshold within
      // the window (acceleration x window < stop_speed). A first-order one's speed is f(x) itself.
      const bool still = model.type() != ModelType::SecondOrderDs ||
                         gen.acceleration().norm() * p.stop_steps * *o.dt < p.stop_speed;
      slow = gen.velocity().norm() < p.stop_speed && still ? slow + 1 : 0;
      if (slow >= p.stop_steps) {
        r.stopped_slow = true;
        break;
      }
    }
    if (st != Status::Running && st != Status::Converged) break;
    if (st == Status::Converged && fixed_steps <= 0) {
      r.stopped_slow = true;  // at the goal to 1e-12: at rest
      break;
    }
  }
  r.x.resize(static_cast<Index>(xs.size()), start.size());
  for (size_t i = 0; i < xs.size(); ++i) r.x.row(static_cast<Index>(i)) = xs[i].transpose();
  return r;
}

// ---- the run ----

namespace detail {

MatrixXd stack(const Demonstrations& d, bool velocities) {
  Index n = 0;
  for (const auto& demo : d.demos) n += demo.samples();
  MatrixXd M(n, d.dim());
  Index r = 0;
  for (const auto& demo : d.demos) {
    M.middleRows(r, demo.samples()) = velocities ? demo.xdot : demo.x;
    r += demo.samples();
  }
  return M;
}

Box enlarged_box(const LasaShape& s, double margin) {
  const MatrixXd train = stack(s.train, false), test = stack(s.test, false);
  MatrixXd all(train.rows() + test.rows(), s.goal.size());
  all << train, test;
  Box b{all.colwise().minCoeff().transpose(), all.colwise().maxCoeff().transpose()};
  const VectorXd w = b.hi - b.lo;
  b.lo -= margin / 2 * w;
  b.hi += margin / 2 * w;
  return b;
}

std::vector<VectorXd> grid_points(const Box& b, int n) {
  const Index d = b.lo.size();
  std::vector<VectorXd> pts;
  long total = 1;
  for (Index j = 0; j < d; ++j) total *= n;
  for (long k = 0; k < total; ++k) {
    VectorXd x(d);
    long r = k;
    for (Index j = 0; j < d; ++j) {
      const int i = static_cast<int>(r % n);
      r /= n;
      x(j) = n == 1 ? (b.lo(j) + b.hi(j)) / 2 : b.lo(j) + (b.hi(j) - b.lo(j)) * i / (n - 1);
    }
    pts.push_back(x);
  }
  return pts;
}

}  // namespace detail

namespace {
using detail::stack;

SplitMetrics evaluate_split(const MethodResult& m, const Demonstrations& demos, const LasaShape& s,
                            const LasaOptions& o, std::vector<MatrixXd>& rollouts, MatrixXd* predictions) {
  SplitMetrics r;
  const MotionModel& model = *m.model;
  if (model.type() == ModelType::FirstOrderDs) {
    const MatrixXd X = stack(demos, false), V = stack(demos, true);
    const MatrixXd F = model.evaluate_rows(X);
    r.rmse = velocity_rmse(F, V);
    r.e_dot = velocity_direction_error(F, V);
    if (predictions) *predictions = F;
  }
  const int n = static_cast<int>(demos.demos.size());
  std::vector<double> dtw(static_cast<size_t>(n)), sea(static_cast<size_t>(n)), fin(static_cast<size_t>(n));
  rollouts.assign(static_cast<size_t>(n), MatrixXd());
  const double reach = o.protocol.reach_share * s.start_distance;
  parallel_for(2 * n, o.threads, [&](int job) {
    const int k = job / 2;
    const Demonstration& d = demos.demos[static_cast<size_t>(k)];
    if (job % 2 == 0) {
      const Index i0 = std::min<Index>(o.protocol.start_index, d.samples() - 1);
      Rollout ro = lasa_rollout(model, d.x.row(i0).transpose(), d.xdot.row(i0).transpose(), m.field, o.protocol);
      dtw[static_cast<size_t>(k)] = dtw_distance(ro.x, d.x);
      fin[static_cast<size_t>(k)] = (ro.x.row(ro.x.rows() - 1).transpose() - s.goal).norm();
      rollouts[static_cast<size_t>(k)] = std::move(ro.x);
    } else {
      const double dt = (d.t(d.samples() - 1) - d.t(0)) / static_cast<double>(d.samples() - 1);
      const Rollout ro = lasa_rollout(model, d.x.row(0).transpose(), d.xdot.row(0).transpose(), m.field, o.protocol,
                                      static_cast<int>(d.samples() - 1), dt);
      sea[static_cast<size_t>(k)] = swept_error_area(ro.x, d.x);
    }
  });
  auto mean = [](const std::vector<double>& v) {
    double t = 0;
    for (double x : v) t += x;
    return v.empty() ? 0.0 : t / static_cast<double>(v.size());
  };
  r.dtwd = mean(dtw);
  r.sea = mean(sea);
  r.final_distance = mean(fin);
  int reached = 0;
  for (double f : fin) reached += f < reach;
  r.reached = n > 0 ? static_cast<double>(reached) / n : 0.0;
  return r;
}

}  // namespace

ShapeResult run_lasa_shape(const LasaShape& shape, const LasaOptions& o) {
  ShapeResult res;
  res.shape = shape;
  res.grid_margin = o.protocol.grid_margin;
  if (shape.goal.size() > 3) throw InvalidArgument("LASA: grid convergence is defined for 2-D and 3-D shapes only");
  // The same grid of starts for every method.
  const std::vector<VectorXd> starts = detail::grid_points(detail::enlarged_box(shape, o.protocol.grid_margin), o.protocol.start_grid);
  const double reach = o.protocol.reach_share * shape.start_distance;
  for (const auto& name : o.methods) {
    MethodResult m;
    m.method = name;
    detail::train_lasa_method(m, shape, o, res.methods);
    m.train = evaluate_split(m, shape.train, shape, o, m.train_rollouts, nullptr);
    m.test = evaluate_split(m, shape.test, shape, o, m.test_rollouts, &m.test_predictions);
    m.grid_rollouts.assign(starts.size(), MatrixXd());
    std::vector<int> ok(starts.size(), 0);
    parallel_for(static_cast<int>(starts.size()), o.threads, [&](int i) {
      const VectorXd& x0 = starts[static_cast<size_t>(i)];
      Rollout ro = lasa_rollout(*m.model, x0, VectorXd::Zero(x0.size()), m.field, o.protocol);
      ok[static_cast<size_t>(i)] = (ro.x.row(ro.x.rows() - 1).transpose() - shape.goal).norm() < reach;
      m.grid_rollouts[static_cast<size_t>(i)] = std::move(ro.x);
    });
    int reached = 0;
    for (int v : ok) reached += v;
    m.grid_convergence = starts.empty() ? 0.0 : static_cast<double>(reached) / static_cast<double>(starts.size());
    if (o.progress)
      o.progress(cat(shape.name, " ", name, ": test RMSE ", m.test.rmse ? cat(*m.test.rmse) : std::string("-"),
                     ", DTWD ", m.test.dtwd, ", grid ", 100 * m.grid_convergence, "%"));
    res.methods.push_back(std::move(m));
  }
  return res;
}

}  // namespace lspbd
