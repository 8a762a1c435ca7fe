#include "lspbd/motion/stable_ds.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/kernel.hpp"
#include "lspbd/core/statistics.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/learn/lssvm_file.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
namespace {
// Seconds since `t0`, for the report's step times.
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

MatrixXd fit_linear_attractor(const Eigen::Ref<const MatrixXd>& X_G, const Eigen::Ref<const MatrixXd>& Xdot,
                              double margin) {
  if (X_G.rows() != Xdot.rows() || X_G.cols() != Xdot.cols() || X_G.rows() < X_G.cols())
    throw InvalidArgument(cat("attractor: need as many velocity as position rows, and at least ", X_G.cols(),
                              " samples; got ", X_G.rows(), " and ", Xdot.rows()));
  if (!(margin > 0) || !std::isfinite(margin))
    throw InvalidArgument(cat("attractor: margin must be > 0, got ", margin));
  // Xdot ~ X_G A^T in least squares, on the directions the demonstrations span: a direction they barely move
  // along (spread below kUnspannedShare of the largest; a height held nearly constant, say) determines no
  // coupling, and a plain solve there turns noise into huge gains that the skew part then carries into the
  // other rows (the paper task: x' 1 mm against y', z' 200 mm gave |A x| ~ 800 mm/s at the starts). There
  // the minimum-norm solution leaves A at 0, and the clamp below makes it the pure contraction -margin.
  Eigen::JacobiSVD<MatrixXd> svd(X_G, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(kUnspannedShare);
  const MatrixXd At = svd.solve(Xdot);
  const MatrixXd A = At.transpose();
  const MatrixXd sym = (A + A.transpose()) / 2, skew = (A - A.transpose()) / 2;
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(sym);
  const VectorXd lambda = eig.eigenvalues().cwiseMin(-margin);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose() + skew;
}

StableDsModel::StableDsModel(std::vector<std::string> names, VectorXd goal, DemoSummary summary, MatrixXd A,
                             Lssvm residual, std::optional<Wsaqf> clf, ClfCorrection correction)
    : MotionModel(ModelType::FirstOrderDs, std::move(names), std::move(goal), summary),
      A_(std::move(A)),
      residual_(std::move(residual)),
      clf_(std::move(clf)),
      correction_(correction) {
  const Index d = dim();
  if (A_.rows() != d || A_.cols() != d || !A_.allFinite())
    throw InvalidArgument(cat("stable DS: the attractor must be a finite ", d, "x", d, " matrix"));
  if (residual_.empty() || residual_.input_dim() != d || residual_.output_dim() != d)
    throw InvalidArgument(cat("stable DS: the residual LS-SVM must map ", d, " inputs to ", d, " outputs"));
  if (clf_ && clf_->dim() != d) throw InvalidArgument(cat("stable DS: the CLF has ", clf_->dim(), " dimensions"));
  if (!(correction_.gamma >= 0) || !(correction_.v0 >= 0) || !(correction_.r > 0) ||
      !std::isfinite(correction_.gamma) || !std::isfinite(correction_.v0) || !std::isfinite(correction_.r))
    throw InvalidArgument("stable DS: the correction needs gamma >= 0, v0 >= 0 and r > 0");
}

void StableDsModel::uncorrected(const Eigen::Ref<const VectorXd>& x_G, Eigen::Ref<VectorXd> out) const noexcept {
  residual_.predict(x_G, out);
  out.noalias() += A_ * x_G;
}

void StableDsModel::compute(const Eigen::Ref<const VectorXd>& s_G, Eigen::Ref<VectorXd> out) const noexcept {
  uncorrected(s_G, out);
  if (clf_) (void)correct_velocity(*clf_, correction_, s_G, out);
}

void StableDsModel::compute_with_derivative(const Eigen::Ref<const VectorXd>& s_G,
                                            const Eigen::Ref<const VectorXd>& direction, double /*fd_step*/,
                                            Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> dout) const noexcept {
  residual_.predict_with_directional_derivative(s_G, direction, out, dout);
  out.noalias() += A_ * s_G;
  dout.noalias() += A_ * direction;  // the prior is linear
  if (clf_) (void)correct_velocity_with_derivative(*clf_, correction_, s_G, direction, out, dout);
}

json StableDsModel::to_json() const {
  json j = MotionModel::to_json();
  j["learner"] = "stable-lssvm";
  j["kind"] = clf_ ? "stable-ds1" : "prior-ds1";
  j["attractor"] = detail::matrix_to_json(A_);
  j["lssvm"] = lssvm_to_json(residual_);
  if (clf_) {
    json terms = json::array();
    for (int l = 0; l < clf_->terms(); ++l)
      terms.push_back({{"P", detail::matrix_to_json(clf_->P()[static_cast<size_t>(l)])},
                       {"mu", detail::vector_to_json(clf_->mu()[static_cast<size_t>(l)])}});
    j["clf"] = {{"P0", detail::matrix_to_json(clf_->P0())},
                {"terms", terms},
                {"scale", clf_->scale()},
                {"gamma", correction_.gamma},
                {"v0", correction_.v0},
                {"r", correction_.r}};
  }
  return j;
}

std::unique_ptr<StableDsModel> stable_ds_from_json(std::vector<std::string> names, VectorXd goal, DemoSummary summary,
                                                   const json& m, const std::string& where) {
  MatrixXd A = detail::get_matrix(m, "attractor", where);
  Lssvm reg = lssvm_from_json(detail::get_key(m, "lssvm", where), where + ": key 'lssvm'");
  std::optional<Wsaqf> clf;
  ClfCorrection c;
  try {
    if (m.contains("clf")) {
      const json& j = m["clf"];
      const std::string w = where + ": key 'clf'";
      std::vector<MatrixXd> P;
      std::vector<VectorXd> mu;
      const json& terms = detail::get_key(j, "terms", w);
      if (!terms.is_array()) throw InputError(cat(w, ": key 'terms' must be an array"));
      for (const auto& t : terms) {
        P.push_back(detail::get_matrix(t, "P", w));
        mu.push_back(detail::get_vector(t, "mu", w));
      }
      clf = Wsaqf(detail::get_matrix(j, "P0", w), std::move(P), std::move(mu), detail::get_number(j, "scale", w));
      c.gamma = detail::get_number(j, "gamma", w);
      c.v0 = detail::get_number(j, "v0", w);
      c.r = detail::get_number(j, "r", w);
    }
    return std::make_unique<StableDsModel>(std::move(names), std::move(goal), summary, std::move(A), std::move(reg),
                                           std::move(clf), c);
  } catch (const InvalidArgument& e) {
    throw InputError(cat(where, ": ", e.what()));
  }
}

namespace {

// The residual LS-SVM conditioned on r(goal) = 0. Unconditioned, r(0) is the kernel smoother's average of the
// velocities near the goal (tens of mm/s on a reach), the goal is no equilibrium of the uncorrected field, and
// the CLF correction cancels r(0) by turning like a sign function around the goal (|J_f| ~ |r(0)| / |x|): no
// fixed step can integrate it to the goal. Conditioned, r~(x) = r(x) - r(0) kappa(x) / kappa(0) with
// kappa(x) = k(x, 0) - k(x, X) (K + I/C)^-1 k(X, 0), the least change of the regularised solution (in the
// kernel's norm) that makes r(0) = 0; kappa's weights come from the same factorisation as one more output
// column, and r~ is a kernel expansion over X and the goal (one more support vector, the goal's).
Lssvm fit_goal_anchored(const MatrixXd& X, const MatrixXd& R, const LssvmParams& params) {
  const Index n = X.rows(), d = R.cols();
  MatrixXd Y(n, d + 1);
  Y.leftCols(d) = R;
  Y.col(d) = kernel_matrix(X, Eigen::RowVectorXd::Zero(X.cols()), GaussianKernel{params.sigma});  // k(X, 0)
  const Lssvm both = Lssvm::fit(X, Y, params);
  const MatrixXd& a = both.alpha();  // [alpha | w], w = (K + I/C)^-1 k(X, 0)
  const Eigen::RowVectorXd r0 = Y.col(d).transpose() * a.leftCols(d);
  const double kappa0 = 1.0 - Y.col(d).dot(a.col(d));
  if (!(kappa0 > 1e-12)) return Lssvm::from_parts(params, X, a.leftCols(d), VectorXd::Zero(d), both.fit_info());
  const Eigen::RowVectorXd c = r0 / kappa0;
  MatrixXd support(n + 1, X.cols());
  support << X, Eigen::RowVectorXd::Zero(X.cols());
  MatrixXd alpha(n + 1, d);
  alpha.topRows(n) = a.leftCols(d) + a.col(d) * c;
  alpha.row(n) = -c;
  return Lssvm::from_parts(params, std::move(support), std::move(alpha), VectorXd::Zero(d), both.fit_info());
}

}  // namespace

std::unique_ptr<StableDsModel> train_stable_ds(const Demonstrations& demos, const StableDsOptions& o,
                                               StableDsReport* report) {
  const VectorXd goal = checked_training_goal(demos, o.goal, o.stride);
  const TrainingPairs p = training_pairs(demos, ModelType::FirstOrderDs, goal, o.stride);
  const Index d = demos.dim();
  const DemoSummary summary = summarise_demos(demos, goal, o.stride);

  // Scales of the demonstrations that the rules are stated in.
  std::vector<double> rates, speeds;
  for (Index i = 0; i < p.X.rows(); ++i) {
    const double r = p.X.row(i).norm(), s = p.Y.row(i).norm();
    speeds.push_back(s);
    if (r > 1e-9 * summary.extent) rates.push_back(s / r);
  }
  const double rate = median(rates), speed = median(speeds);
  if (!(rate > 0) || !(speed > 0)) throw InvalidArgument("stable DS: the demonstrations do not move");

  StableDsReport rep;
  rep.margin = o.margin_factor * rate;
  const MatrixXd A = o.prior ? fit_linear_attractor(p.X, p.Y, rep.margin) : MatrixXd::Zero(d, d);
  const MatrixXd R = p.Y - p.X * A.transpose();  // what the LS-SVM learns

  if (o.lssvm) {
    rep.lssvm = *o.lssvm;
    rep.lssvm.bias = false;
    rep.lodo_rms = std::numeric_limits<double>::quiet_NaN();
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    GridSearchOptions g;
    for (double f : o.sigma_factors) g.sigmas.push_back(f * summary.extent);
    g.Cs = o.Cs;
    g.bias = false;
    g.threads = o.threads;
    const GridSearchResult r = select_by_block_cv(p.X, R, p.block, g);
    rep.lssvm = r.best;
    rep.lodo_rms = r.best_score;
    rep.on_edge = r.on_edge;
    rep.selection_seconds = since(t0);
  }
  auto t0 = std::chrono::steady_clock::now();
  Lssvm residual = o.anchor_goal ? fit_goal_anchored(p.X, R, rep.lssvm) : Lssvm::fit(p.X, R, rep.lssvm);
  rep.fit_seconds = since(t0);

  std::optional<Wsaqf> clf;
  ClfCorrection c;
  if (o.clf) {
    t0 = std::chrono::steady_clock::now();
    ClfFitOptions cf = o.clf_fit;
    cf.threads = o.threads;
    ClfFit fit;
    if (o.clf_given) {
      if (o.clf_given->dim() != d) throw InvalidArgument(cat("stable DS: the given CLF has ", o.clf_given->dim(), " dimensions"));
      fit.clf = *o.clf_given;
    } else {
      fit = fit_clf(p.X, p.Y, cf);
    }
    rep.clf_seconds = since(t0);
    clf = fit.clf;
    rep.violated_share = fit.violated_share;
    rep.clf_terms = fit.clf.terms();
    c.gamma = o.gamma_factor * rate;
    c.v0 = o.v0_factor * speed;
    if (o.floor_radius > 0) {
      c.r = o.floor_radius;
    } else {
      double start = 0;
      for (const auto& demo : demos.demos) start += (demo.x.row(0).transpose() - goal).norm();
      c.r = 0.1 * start / static_cast<double>(demos.demos.size());
    }
  }
  if (report) *report = rep;
  return std::make_unique<StableDsModel>(demos.names, goal, summary, A, std::move(residual), std::move(clf), c);
}

namespace {

// prior-ds1 and stable-ds1: the stated rules of StableDsOptions, with what the settings fix or widen.
std::unique_ptr<MotionModel> learn_stable(bool clf, const Demonstrations& demos, const LearnSettings& s,
                                          LearnReport* report) {
  const char* name = clf ? "stable-ds1" : "prior-ds1";
  detail::require_sigma_and_C_together(s, name);
  detail::reject_approx(s, name);
  StableDsOptions o;
  o.clf = clf;
  o.goal = s.goal;
  o.stride = s.stride;
  o.threads = s.threads;
  o.floor_radius = s.floor_radius;
  if (s.convergence_rate_factor) o.gamma_factor = *s.convergence_rate_factor;
  o.clf_given = s.clf;
  if (s.sigma) o.lssvm = LssvmParams{*s.sigma, *s.C, false};
  if (!s.sigma_factors.empty()) o.sigma_factors = s.sigma_factors;
  if (!s.Cs.empty()) o.Cs = s.Cs;
  StableDsReport rep;
  auto model = train_stable_ds(demos, o, &rep);
  auto& c = report->chosen;
  c = {{"sigma", rep.lssvm.sigma}, {"C", rep.lssvm.C}, {"margin", rep.margin}};
  if (std::isfinite(rep.lodo_rms)) c.insert(c.end(), {{"lodo_rms", rep.lodo_rms}, {"on_edge", rep.on_edge}});
  if (clf)
    c.insert(c.end(), {{"clf_terms", rep.clf_terms},
                       {"clf_violated_share", rep.violated_share},
                       {"gamma", model->correction().gamma},
                       {"v0", model->correction().v0},
                       {"floor_radius", model->correction().r}});
  report->fit = {{"training_pairs", static_cast<double>(model->residual().size())}};
  report->seconds = {{"selection", rep.selection_seconds}, {"fit", rep.fit_seconds}};
  if (clf) report->seconds.emplace_back("clf", rep.clf_seconds);
  return model;
}

ModelKind stable_kind(bool clf) {
  ModelKind k;
  k.name = clf ? "stable-ds1" : "prior-ds1";
  k.description =
      clf ? "linear attractor + no-bias LS-SVM residual + learned CLF correction: converges from every start"
          : "linear attractor prior + no-bias LS-SVM residual (falls back to the attractor off the data)";
  k.type = ModelType::FirstOrderDs;
  k.stable = clf;
  k.learner = "stable-lssvm";
  k.learn = [clf](const Demonstrations& d, const LearnSettings& s, LearnReport* r) {
    return learn_stable(clf, d, s, r);
  };
  k.load = [](ModelHeader h, const json& m, const std::string& where) -> std::unique_ptr<MotionModel> {
    return stable_ds_from_json(std::move(h.names), std::move(h.goal), h.demos, m, where);
  };
  return k;
}

}  // namespace

std::vector<ModelKind> detail::stable_ds_kinds() { return {stable_kind(false), stable_kind(true)}; }

}  // namespace lspbd
