#include "lspbd/motion/gmr.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "learn/detail/gaussian.hpp"
#include "lspbd/core/error.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;
using detail::kLog2Pi;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

GmrMotionModel::GmrMotionModel(std::vector<std::string> names, VectorXd goal, DemoSummary summary, Gmm gmm)
    : MotionModel(ModelType::FirstOrderDs, std::move(names), std::move(goal), summary), gmm_(std::move(gmm)) {
  const Index d = dim();
  const int K = gmm_.components();
  if (K < 1 || K > kMaxGmrComponents)
    throw InvalidArgument(cat("GMR: the mixture needs 1 to ", kMaxGmrComponents, " components, got ", K));
  if (gmm_.dim() != 2 * d)
    throw InvalidArgument(cat("GMR: the mixture has ", gmm_.dim(), " dimensions; [x, xdot] needs ", 2 * d));
  log_scale_.resize(K);
  gmm_.weights /= gmm_.weights.sum();  // priors, whatever scale a file gave them
  for (int k = 0; k < K; ++k) {
    const auto& mu = gmm_.means[static_cast<size_t>(k)];
    const auto& S = gmm_.covariances[static_cast<size_t>(k)];
    if (mu.size() != 2 * d || S.rows() != 2 * d || S.cols() != 2 * d || !mu.allFinite() || !S.allFinite())
      throw InvalidArgument(cat("GMR: component ", k, " has a mean or covariance of the wrong size or non-finite"));
    if (!(gmm_.weights(k) > 0) || !std::isfinite(gmm_.weights(k)))
      throw InvalidArgument(cat("GMR: component ", k, " needs a finite weight > 0"));
    // Beyond this magnitude the regression and the densities overflow (as the LS-SVM's inputs, 1e150).
    if (mu.cwiseAbs().maxCoeff() > 1e150 || S.cwiseAbs().maxCoeff() > 1e150)
      throw InvalidArgument(cat("GMR: component ", k, " has a value beyond 1e150 in magnitude"));
    Eigen::LLT<MatrixXd> llt(S.topLeftCorner(d, d));
    if (llt.info() != Eigen::Success)
      throw InvalidArgument(cat("GMR: component ", k, ": the position covariance is not positive definite"));
    const MatrixXd L = llt.matrixL();
    l_inv_.push_back(L.triangularView<Eigen::Lower>().solve(MatrixXd::Identity(d, d)));
    gain_.push_back(llt.solve(S.bottomLeftCorner(d, d).transpose()).transpose());  // S_yx S_xx^-1
    if (!gain_.back().allFinite() || !l_inv_.back().allFinite())
      throw InvalidArgument(cat("GMR: component ", k, ": the position covariance is numerically singular"));
    mu_x_.push_back(mu.head(d));
    mu_y_.push_back(mu.tail(d));
    log_scale_(k) =
        std::log(gmm_.weights(k)) - L.diagonal().array().log().sum() - 0.5 * static_cast<double>(d) * kLog2Pi;
  }
}

void GmrMotionModel::compute(const Eigen::Ref<const VectorXd>& s_G, Eigen::Ref<VectorXd> out) const noexcept {
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;  // on the stack
  const Index d = dim();
  const int K = gmm_.components();
  assert(s_G.size() == d && out.size() == d);
  double logp[kMaxGmrComponents];
  double top = -std::numeric_limits<double>::infinity();
  Vec diff(d), z(d);
  for (int k = 0; k < K; ++k) {
    diff = s_G - mu_x_[static_cast<size_t>(k)];
    z.noalias() = l_inv_[static_cast<size_t>(k)] * diff;  // L^-1 is lower triangular; d is small
    logp[k] = log_scale_(k) - 0.5 * z.squaredNorm();
    top = std::max(top, logp[k]);
  }
  // E[xdot | x] = sum_k h_k(x) (mu_y,k + S_yx,k S_xx,k^-1 (x - mu_x,k)), h from a stable softmax.
  out.setZero();
  double total = 0;
  for (int k = 0; k < K; ++k) {
    const double h = std::exp(logp[k] - top);
    total += h;
    diff = s_G - mu_x_[static_cast<size_t>(k)];
    z = mu_y_[static_cast<size_t>(k)];
    z.noalias() += gain_[static_cast<size_t>(k)] * diff;
    out += h * z;
  }
  out /= total;
}

json GmrMotionModel::to_json() const {
  json j = MotionModel::to_json();
  j["learner"] = "gmr";
  j["kind"] = "gmr";
  json comps = json::array();
  for (int k = 0; k < gmm_.components(); ++k)
    comps.push_back({{"weight", gmm_.weights(k)},
                     {"mean", detail::vector_to_json(gmm_.means[static_cast<size_t>(k)])},
                     {"covariance", detail::matrix_to_json(gmm_.covariances[static_cast<size_t>(k)])}});
  j["gmm"] = {{"components", comps}, {"log_likelihood", gmm_.log_likelihood}};
  return j;
}

std::unique_ptr<GmrMotionModel> gmr_from_json(std::vector<std::string> names, VectorXd goal, DemoSummary summary,
                                              const json& j, const std::string& where) {
  const json& comps = detail::get_key(j, "components", where);
  if (!comps.is_array() || comps.empty() || comps.size() > static_cast<size_t>(kMaxGmrComponents))
    throw InputError(cat(where, ": key 'components' must be an array of 1 to ", kMaxGmrComponents, " components"));
  Gmm g;
  g.weights.resize(static_cast<Index>(comps.size()));
  for (size_t k = 0; k < comps.size(); ++k) {
    const std::string w = cat(where, ": component ", k);
    g.weights(static_cast<Index>(k)) = detail::get_number(comps[k], "weight", w);
    g.means.push_back(detail::get_vector(comps[k], "mean", w));
    g.covariances.push_back(detail::get_matrix(comps[k], "covariance", w));
  }
  try {
    return std::make_unique<GmrMotionModel>(std::move(names), std::move(goal), summary, std::move(g));
  } catch (const InvalidArgument& e) {
    throw InputError(cat(where, ": ", e.what()));
  }
}

std::unique_ptr<GmrMotionModel> train_gmr(const Demonstrations& demos, const GmrTrainOptions& options) {
  const VectorXd goal = checked_training_goal(demos, options.goal, options.stride);
  const TrainingPairs p = training_pairs(demos, ModelType::FirstOrderDs, goal, options.stride);
  MatrixXd joint(p.X.rows(), 2 * p.X.cols());
  joint << p.X, p.Y;
  BicSelection s =
      select_gmm_by_bic(joint, options.min_components, options.max_components, options.em, options.threads);
  return std::make_unique<GmrMotionModel>(demos.names, goal, summarise_demos(demos, goal, options.stride),
                                          std::move(s.best));
}

ModelKind detail::gmr_kind() {
  ModelKind k;
  k.name = "gmr";
  k.description = "GMM/GMR first-order DS xdot = E[xdot | x], components chosen by BIC (Calinon)";
  k.type = ModelType::FirstOrderDs;
  k.stable = false;
  k.learner = "gmr";
  k.learn = [](const Demonstrations& demos, const LearnSettings& s, LearnReport* report) {
    if (s.sigma || s.C) throw InvalidArgument("gmr takes no --sigma or --C (BIC chooses the number of components)");
    reject_approx(s, "gmr");
    GmrTrainOptions o;
    o.goal = s.goal;
    o.stride = s.stride;
    o.max_components = s.max_components;
    o.threads = s.threads;
    auto model = train_gmr(demos, o);
    const int K = model->gmm().components();
    report->chosen = {{"components", K}, {"on_edge", K == o.max_components && o.max_components > 1}};
    report->fit = {{"log_likelihood", model->gmm().log_likelihood}};
    return std::unique_ptr<MotionModel>(std::move(model));
  };
  k.load = [](ModelHeader h, const json& m, const std::string& where) -> std::unique_ptr<MotionModel> {
    return gmr_from_json(std::move(h.names), std::move(h.goal), h.demos, detail::get_key(m, "gmm", where),
                         where + ": key 'gmm'");
  };
  return k;
}

}  // namespace lspbd
