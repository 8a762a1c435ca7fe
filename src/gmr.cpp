#include "lspbd/gmr.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "detail/format.hpp"
#include "detail/json.hpp"
#include "detail/kmeanspp.hpp"
#include "lspbd/error.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

namespace {

constexpr double kLog2Pi = 1.8378770664093453;

double logsumexp(const Eigen::Ref<const VectorXd>& v) {
  const double m = v.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((v.array() - m).exp().sum());
}

// log N(x; mu, S) for every row of X, with S = L L^T.
VectorXd log_gaussian(const Eigen::Ref<const MatrixXd>& X, const VectorXd& mu, const Eigen::LLT<MatrixXd>& llt) {
  const Index D = X.cols();
  MatrixXd Z = (X.rowwise() - mu.transpose()).transpose();  // D x N
  llt.matrixL().solveInPlace(Z);
  const double log_det = 2 * llt.matrixLLT().diagonal().array().log().sum();
  return (-0.5 * (Z.colwise().squaredNorm().array() + log_det + D * kLog2Pi)).transpose();
}

Eigen::LLT<MatrixXd> factor(const MatrixXd& S, int k) {
  Eigen::LLT<MatrixXd> llt(S);
  if (llt.info() != Eigen::Success)
    throw NumericalError(
        cat("GMM: covariance of component ", k, " is not positive definite (raise the covariance floor)"));
  return llt;
}

// Log-responsibilities N x K and the total log-likelihood.
double e_step(const Eigen::Ref<const MatrixXd>& X, const Gmm& g, MatrixXd& logr) {
  const int K = g.components();
  logr.resize(X.rows(), K);
  for (int k = 0; k < K; ++k)
    logr.col(k) =
        log_gaussian(X, g.means[static_cast<size_t>(k)], factor(g.covariances[static_cast<size_t>(k)], k)).array() +
        std::log(g.weights(k));
  double total = 0;
  for (Index i = 0; i < X.rows(); ++i) {
    const double l = logsumexp(logr.row(i).transpose());
    logr.row(i).array() -= l;
    total += l;
  }
  return total;
}

void check_data(const Eigen::Ref<const MatrixXd>& X, int K) {
  if (X.cols() < 1) throw InvalidArgument("GMM: the data have no columns");
  if (X.rows() < K) throw InvalidArgument(cat("GMM: ", K, " components need at least as many samples, got ", X.rows()));
  if (!X.allFinite()) throw InvalidArgument("GMM: the data have a NaN or infinite value");
}

Gmm em_run(const Eigen::Ref<const MatrixXd>& X, const GmmOptions& o, unsigned seed, double floor) {
  const int K = o.components;
  const Index N = X.rows(), D = X.cols();
  // Start: k-means++ seeds, a few Lloyd iterations, then each cluster's share, mean and covariance.
  std::vector<Index> seeds = detail::kmeanspp(X, K, seed);
  MatrixXd centres(K, D);
  for (int k = 0; k < K; ++k) centres.row(k) = X.row(seeds[static_cast<size_t>(k) % seeds.size()]);
  std::vector<int> label(static_cast<size_t>(N), 0);
  for (int it = 0; it < 10; ++it) {
    for (Index i = 0; i < N; ++i) {
      Index best = 0;
      (centres.rowwise() - X.row(i)).rowwise().squaredNorm().minCoeff(&best);
      label[static_cast<size_t>(i)] = static_cast<int>(best);
    }
    MatrixXd sum = MatrixXd::Zero(K, D);
    VectorXd count = VectorXd::Zero(K);
    for (Index i = 0; i < N; ++i) {
      sum.row(label[static_cast<size_t>(i)]) += X.row(i);
      count(label[static_cast<size_t>(i)]) += 1;
    }
    for (int k = 0; k < K; ++k)
      if (count(k) > 0) centres.row(k) = sum.row(k) / count(k);
  }
  const VectorXd data_mean = X.colwise().mean().transpose();
  const MatrixXd Xc = X.rowwise() - data_mean.transpose();
  const MatrixXd data_cov = Xc.transpose() * Xc / static_cast<double>(N);
  MatrixXd R = MatrixXd::Zero(N, K);  // responsibilities
  for (Index i = 0; i < N; ++i) R(i, label[static_cast<size_t>(i)]) = 1;

  Gmm g;
  g.weights.resize(K);
  g.means.assign(static_cast<size_t>(K), VectorXd::Zero(D));
  g.covariances.assign(static_cast<size_t>(K), data_cov);
  MatrixXd logr;
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 0;; ++it) {
    // M step (with the covariance floor).
    for (int k = 0; k < K; ++k) {
      const double nk = R.col(k).sum();
      auto& mu = g.means[static_cast<size_t>(k)];
      auto& S = g.covariances[static_cast<size_t>(k)];
      if (nk < 1e-8 * static_cast<double>(N)) {  // an empty component restarts at the worst-explained sample
        Index worst = 0;
        if (logr.size() > 0) logr.rowwise().maxCoeff().minCoeff(&worst);
        mu = X.row(worst).transpose();
        S = data_cov / (K * K);
        S.diagonal().array() += floor;
        g.weights(k) = 1.0 / static_cast<double>(N);
        continue;
      }
      mu = (X.transpose() * R.col(k)) / nk;
      const MatrixXd C = X.rowwise() - mu.transpose();
      S.noalias() = C.transpose() * (C.array().colwise() * R.col(k).array()).matrix() / nk;
      S.diagonal().array() += floor;
      g.weights(k) = nk / static_cast<double>(N);
    }
    g.weights /= g.weights.sum();
    const double ll = e_step(X, g, logr);
    g.log_likelihood = ll;
    g.iterations = it + 1;
    if (!std::isfinite(ll)) throw NumericalError("GMM: the log-likelihood is not finite (rescale the data)");
    if (ll - previous < o.tolerance * static_cast<double>(N) || it + 1 >= o.max_iterations) break;
    previous = ll;
    R = logr.array().exp();
  }
  return g;
}

}  // namespace

double Gmm::parameter_count() const noexcept {
  const double K = components(), D = static_cast<double>(dim());
  return K - 1 + K * D + K * D * (D + 1) / 2;
}

Gmm fit_gmm(const Eigen::Ref<const MatrixXd>& X, const GmmOptions& o) {
  if (o.components < 1) throw InvalidArgument(cat("GMM: components must be >= 1, got ", o.components));
  if (o.restarts < 1 || o.max_iterations < 1) throw InvalidArgument("GMM: restarts and max_iterations must be >= 1");
  if (!(o.covariance_floor >= 0) || !std::isfinite(o.covariance_floor))
    throw InvalidArgument(cat("GMM: covariance_floor must be >= 0, got ", o.covariance_floor));
  check_data(X, o.components);
  const MatrixXd Xc = X.rowwise() - X.colwise().mean();
  const double mean_var = Xc.squaredNorm() / static_cast<double>(X.rows() * X.cols());
  // Without a floor a degenerate direction would make a covariance singular; keep a round-off floor.
  const double floor = std::max(o.covariance_floor * mean_var, 1e-12 * std::max(mean_var, 1e-300));
  Gmm best;
  bool have = false;
  for (int r = 0; r < o.restarts; ++r) {
    Gmm g = em_run(X, o, o.seed + 7919u * static_cast<unsigned>(r), floor);
    if (!have || g.log_likelihood > best.log_likelihood) best = std::move(g), have = true;
  }
  return best;
}

double log_likelihood(const Gmm& gmm, const Eigen::Ref<const MatrixXd>& X) {
  if (X.cols() != gmm.dim())
    throw InvalidArgument(cat("GMM: data have ", X.cols(), " columns, the mixture ", gmm.dim()));
  MatrixXd logr;
  return e_step(X, gmm, logr);
}

double bic(const Gmm& gmm, const Eigen::Ref<const MatrixXd>& X) {
  return -2 * log_likelihood(gmm, X) + gmm.parameter_count() * std::log(static_cast<double>(X.rows()));
}

BicSelection select_gmm_by_bic(const Eigen::Ref<const MatrixXd>& X, int min_k, int max_k, const GmmOptions& options) {
  if (min_k < 1 || max_k < min_k || max_k > kMaxGmrComponents)
    throw InvalidArgument(
        cat("GMM: need 1 <= min components <= max components <= ", kMaxGmrComponents, ", got ", min_k, " and ", max_k));
  BicSelection s;
  s.min_k = min_k;
  double best = std::numeric_limits<double>::infinity();
  for (int k = min_k; k <= std::min<Index>(max_k, X.rows()); ++k) {
    GmmOptions o = options;
    o.components = k;
    Gmm g = fit_gmm(X, o);
    const double b = -2 * g.log_likelihood + g.parameter_count() * std::log(static_cast<double>(X.rows()));
    s.bic.push_back(b);
    if (b < best) best = b, s.best = std::move(g);
  }
  return s;
}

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
  BicSelection s = select_gmm_by_bic(joint, options.min_components, options.max_components, options.em);
  return std::make_unique<GmrMotionModel>(demos.names, goal, summarise_demos(demos, goal, options.stride),
                                          std::move(s.best));
}

}  // namespace lspbd
