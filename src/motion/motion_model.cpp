#include "lspbd/motion/motion_model.hpp"

#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/statistics.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/motion/registry.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

const char* to_string(ModelType type) noexcept {
  switch (type) {
    case ModelType::PositionRecursion:
      return "position";
    case ModelType::FirstOrderDs:
      return "ds1";
    case ModelType::SecondOrderDs:
      return "ds2";
  }
  return "?";
}

ModelType model_type_from_string(const std::string& name) {
  if (name == "position") return ModelType::PositionRecursion;
  if (name == "ds1") return ModelType::FirstOrderDs;
  if (name == "ds2") return ModelType::SecondOrderDs;
  throw InvalidArgument(cat("model type '", name, "' is not one of position, ds1, ds2"));
}

MotionModel::MotionModel(ModelType type, std::vector<std::string> names, VectorXd goal, DemoSummary summary)
    : type_(type), names_(std::move(names)), goal_(std::move(goal)), summary_(summary) {
  if (goal_.size() != dim())
    throw InvalidArgument(cat("motion model: the goal has ", goal_.size(), " entries for ", dim(), " dimensions"));
  if (state_dim() > kMaxStateDim)
    throw InvalidArgument(
        cat("motion model: a state of ", state_dim(), " entries is more than the supported ", kMaxStateDim));
}

Index MotionModel::state_dim() const noexcept { return type_ == ModelType::SecondOrderDs ? 2 * dim() : dim(); }

std::vector<std::string> MotionModel::input_names() const {
  std::vector<std::string> in = names_;
  if (type_ == ModelType::SecondOrderDs)
    for (const auto& n : names_) in.push_back("d_" + n);
  return in;
}

std::vector<std::string> MotionModel::output_names() const {
  std::vector<std::string> out;
  const char* prefix = type_ == ModelType::PositionRecursion ? "next_" : "d_";
  for (const auto& n : names_) out.push_back(prefix + n);
  if (type_ == ModelType::SecondOrderDs)
    for (const auto& n : names_) out.push_back("dd_" + n);
  return out;
}

void MotionModel::evaluate(const Eigen::Ref<const VectorXd>& state, const Eigen::Ref<const VectorXd>& goal,
                           Eigen::Ref<VectorXd> out) const noexcept {
  assert(state.size() == state_dim() && goal.size() == dim() && out.size() == output_dim());
  // The goal frame: positions relative to the goal; velocities are frame-independent.
  alignas(64) double buffer[kMaxStateDim];
  Eigen::Map<VectorXd> s_G(buffer, state_dim());
  const Index n = dim();
  s_G = state;
  s_G.head(n) -= goal;
  compute(s_G, out);
  if (type_ == ModelType::PositionRecursion) out += goal;  // the next position, back in absolute coordinates
}

void MotionModel::evaluate_with_derivative(const Eigen::Ref<const VectorXd>& state,
                                           const Eigen::Ref<const VectorXd>& goal,
                                           const Eigen::Ref<const VectorXd>& direction, double fd_step,
                                           Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> dout) const noexcept {
  assert(state.size() == state_dim() && goal.size() == dim() && direction.size() == state_dim() &&
         out.size() == output_dim() && dout.size() == output_dim());
  alignas(64) double buffer[kMaxStateDim];
  Eigen::Map<VectorXd> s_G(buffer, state_dim());
  s_G = state;
  s_G.head(dim()) -= goal;
  compute_with_derivative(s_G, direction, fd_step, out, dout);
  // The next position back in absolute coordinates; the goal shift is constant, so dout is unchanged.
  if (type_ == ModelType::PositionRecursion) out += goal;
}

bool MotionModel::step(const Eigen::Ref<const VectorXd>& state, const Eigen::Ref<const VectorXd>& goal, double dt,
                       Eigen::Ref<VectorXd> next, Eigen::Ref<VectorXd> memo, bool memo_valid) const noexcept {
  assert(state.size() == state_dim() && goal.size() == dim() && next.size() == state_dim() &&
         memo.size() == state_dim());
  if (!has_step()) return false;
  alignas(64) double buffer[kMaxStateDim];
  Eigen::Map<VectorXd> s_G(buffer, state_dim());
  s_G = state;
  s_G.head(dim()) -= goal;
  compute_step(s_G, dt, next, memo, memo_valid);
  next.head(dim()) += goal;
  return true;
}

double MotionModel::lyapunov(const Eigen::Ref<const VectorXd>& position, const Eigen::Ref<const VectorXd>& goal,
                             Eigen::Ref<VectorXd> grad) const noexcept {
  assert(position.size() == dim() && goal.size() == dim() && grad.size() == dim());
  if (!has_lyapunov()) {
    grad.setZero();
    return 0.0;
  }
  alignas(64) double buffer[kMaxStateDim];
  Eigen::Map<VectorXd> x_G(buffer, dim());
  x_G = position - goal;
  return compute_lyapunov(x_G, grad);
}

double MotionModel::compute_lyapunov(const Eigen::Ref<const VectorXd>&, Eigen::Ref<VectorXd> grad) const noexcept {
  grad.setZero();
  return 0.0;
}

void MotionModel::compute_step(const Eigen::Ref<const VectorXd>&, double, Eigen::Ref<VectorXd>, Eigen::Ref<VectorXd>,
                               bool) const noexcept {}

void MotionModel::compute_with_derivative(const Eigen::Ref<const VectorXd>& s_G,
                                          const Eigen::Ref<const VectorXd>& direction, double fd_step,
                                          Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> dout) const noexcept {
  compute(s_G, out);
  const double length = direction.norm();
  if (!(length > 0)) {
    dout.setZero();
    return;
  }
  alignas(64) double buffer[3 * kMaxStateDim];
  Eigen::Map<VectorXd> s_h(buffer, state_dim()), fp(buffer + kMaxStateDim, output_dim()),
      fm(buffer + 2 * kMaxStateDim, output_dim());
  const double h = fd_step / length;
  s_h = s_G + h * direction;
  compute(s_h, fp);
  s_h = s_G - h * direction;
  compute(s_h, fm);
  dout = (fp - fm) / (2 * h);
}

MatrixXd MotionModel::evaluate_rows(const Eigen::Ref<const MatrixXd>& X) const {
  if (X.cols() != state_dim())
    throw InvalidArgument(
        cat("motion model: ", X.cols(), " input columns, the ", to_string(type_), " model takes ", state_dim()));
  MatrixXd out(output_dim(), X.rows());
  VectorXd s(state_dim());
  for (Index i = 0; i < X.rows(); ++i) {
    s = X.row(i).transpose();
    evaluate(s, out.col(i));
  }
  return out.transpose();
}

json MotionModel::to_json() const {
  return json{{"model_type", to_string(type_)},
              {"names", names_},
              {"goal", detail::vector_to_json(goal_)},
              {"demos",
               {{"sample_period", summary_.sample_period},
                {"stride", summary_.stride},
                {"longest_duration", summary_.longest_duration},
                {"mean_speed", summary_.mean_speed},
                {"extent", summary_.extent},
                {"peak_speed", summary_.peak_speed},
                {"acceleration_p99", summary_.acceleration_p99},
                {"recorded_period", summary_.recorded_period},
                {"unit", summary_.unit}}}};
}

TrainingPairs training_pairs(const Demonstrations& demos, ModelType type, const Eigen::Ref<const VectorXd>& goal,
                             int stride) {
  demos.validate();
  if (goal.size() != demos.dim())
    throw InvalidArgument(
        cat("goal has ", goal.size(), " entries, the demonstrations have ", demos.dim(), " dimensions"));
  const Index n = demos.dim();
  const int order = type == ModelType::PositionRecursion ? 0 : type == ModelType::FirstOrderDs ? 1 : 2;
  std::vector<Kinematics> ks;
  Index total = 0;
  for (const auto& d : demos.demos) {
    ks.push_back(differentiate(d, order, stride));
    total += type == ModelType::PositionRecursion ? ks.back().t.size() - 1 : ks.back().t.size();
  }
  const Index in = type == ModelType::SecondOrderDs ? 2 * n : n;
  TrainingPairs p{MatrixXd(total, in), MatrixXd(total, in), {}};
  Index r = 0;
  for (size_t k = 0; k < ks.size(); ++k) {
    const Kinematics& kin = ks[k];
    const Index m = kin.t.size();
    const MatrixXd x_G = kin.x.rowwise() - goal.transpose();
    switch (type) {
      case ModelType::PositionRecursion:  // eq. 1: x_i -> x_{i+1}
        p.X.middleRows(r, m - 1) = x_G.topRows(m - 1);
        p.Y.middleRows(r, m - 1) = x_G.bottomRows(m - 1);
        r += m - 1;
        break;
      case ModelType::FirstOrderDs:  // eq. 2: x_i -> xdot_i
        p.X.middleRows(r, m) = x_G;
        p.Y.middleRows(r, m) = kin.xdot;
        r += m;
        break;
      case ModelType::SecondOrderDs:  // eq. 2, 7: [x_i, xdot_i] -> [xdot_i, xddot_i]
        p.X.middleRows(r, m) << x_G, kin.xdot;
        p.Y.middleRows(r, m) << kin.xdot, kin.xddot;
        r += m;
        break;
    }
    p.block.insert(p.block.end(), static_cast<size_t>(type == ModelType::PositionRecursion ? m - 1 : m),
                   static_cast<int>(k));
  }
  if (total < 2)
    throw InvalidArgument(cat("the demonstrations give ", total, " training pairs for a ", to_string(type),
                              " model; at least 2 are needed (lower the stride?)"));
  return p;
}

DemoSummary summarise_demos(const Demonstrations& demos, const Eigen::Ref<const VectorXd>& goal, int stride) {
  DemoSummary s;
  s.sample_period = demos.mean_sampling_period();
  s.stride = stride;
  s.longest_duration = demos.longest_duration();
  double length = 0, time = 0;
  for (const auto& d : demos.demos) {
    for (Index i = 1; i < d.samples(); ++i) length += (d.x.row(i) - d.x.row(i - 1)).norm();
    time += d.t(d.samples() - 1) - d.t(0);
    for (Index i = 0; i < d.samples(); ++i) s.extent = std::max(s.extent, (d.x.row(i) - goal.transpose()).norm());
  }
  s.mean_speed = time > 0 ? length / time : 0;
  // The pace: the recording's, when training measured it before downsampling; else these samples'.
  const RecordedPace pace = demos.recorded_pace ? *demos.recorded_pace : measure_pace(demos);
  s.peak_speed = pace.peak_speed;
  s.acceleration_p99 = pace.acceleration_p99;
  if (demos.recorded_pace) s.recorded_period = pace.sample_period;
  s.unit = demos.unit;
  return s;
}

VectorXd checked_training_goal(const Demonstrations& demos, const std::optional<VectorXd>& goal, int stride) {
  demos.validate();
  if (stride < 1) throw InvalidArgument(cat("stride must be >= 1, got ", stride));
  VectorXd g = goal ? *goal : demos.mean_final_position();
  if (g.size() != demos.dim())
    throw InvalidArgument(cat("goal has ", g.size(), " entries, the demonstrations have ", demos.dim(), " dimensions (",
                              demos.names.size(), " columns)"));
  if (!g.allFinite()) throw InvalidArgument("goal has a NaN or infinite entry");
  return g;
}

void save_motion_model(const std::filesystem::path& path, const MotionModel& model, const json* training) {
  json j{{"format", kMotionModelFormat}, {"version", kMotionModelVersion}, {"model", model.to_json()}};
  if (training && !training->is_null()) j["training"] = *training;
  write_versioned_json(path, j);  // atomic, and refuses what load_motion_model would not read back
}

std::unique_ptr<MotionModel> load_motion_model(const std::filesystem::path& path) {
  const std::string file = path.string();
  const json j = read_versioned_json(path, kMotionModelFormat, kMotionModelVersion);
  return motion_model_from_json(detail::get_key(j, "model", file), cat(file, ": key 'model'"));
}

std::unique_ptr<MotionModel> motion_model_from_json(const json& m, const std::string& where) {
  if (!m.is_object()) throw InputError(cat(where, ": expected an object"));
  const std::string type_name = detail::get_string(m, "model_type", where);
  ModelType type{};
  try {
    type = model_type_from_string(type_name);
  } catch (const InvalidArgument& e) {
    throw InputError(cat(where, ": ", e.what()));
  }
  const auto names = detail::get_strings(m, "names", where);
  if (names.empty()) throw InputError(cat(where, ": key 'names' is empty"));
  const VectorXd goal = detail::get_vector(m, "goal", where);
  const json& d = detail::get_key(m, "demos", where);
  const std::string dwhere = where + ": key 'demos'";
  DemoSummary s;
  s.sample_period = detail::get_number(d, "sample_period", dwhere);
  s.stride = detail::get_int(d, "stride", dwhere);
  s.longest_duration = detail::get_number(d, "longest_duration", dwhere);
  s.mean_speed = detail::get_number(d, "mean_speed", dwhere);
  s.extent = detail::get_number(d, "extent", dwhere);
  // The pace and the unit came later: a file without them has no default pace limits and no stated unit.
  if (d.contains("peak_speed")) s.peak_speed = detail::get_number(d, "peak_speed", dwhere);
  if (d.contains("acceleration_p99")) s.acceleration_p99 = detail::get_number(d, "acceleration_p99", dwhere);
  if (d.contains("recorded_period")) s.recorded_period = detail::get_number(d, "recorded_period", dwhere);
  if (!(s.recorded_period >= 0) || !std::isfinite(s.recorded_period))
    throw InputError(cat(dwhere, ": recorded_period must be a finite number >= 0"));
  if (d.contains("unit")) s.unit = detail::get_string(d, "unit", dwhere);
  if (!(s.peak_speed >= 0) || !(s.acceleration_p99 >= 0) || !std::isfinite(s.peak_speed) ||
      !std::isfinite(s.acceleration_p99))
    throw InputError(cat(dwhere, ": peak_speed and acceleration_p99 must be finite numbers >= 0"));
  if (!s.unit.empty() && !is_unit_name(s.unit))
    throw InputError(cat(dwhere, ": unit must be 1-16 letters, digits or '_'"));
  if (!(s.sample_period > 0) || s.stride < 1 || !(s.longest_duration > 0))
    throw InputError(cat(dwhere, ": sample_period and longest_duration must be > 0 and stride >= 1"));
  const std::string learner = detail::get_string(m, "learner", where);
  return detail::kind_of_file(m, type, learner, where).load({type, names, goal, s}, m, where);
}

}  // namespace lspbd
