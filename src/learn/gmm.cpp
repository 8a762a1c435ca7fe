#include "lspbd/learn/gmm.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "learn/detail/gaussian.hpp"
#include "learn/detail/kmeanspp.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"

namespace lspbd {
using detail::cat;
using detail::kLog2Pi;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

namespace {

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

BicSelection select_gmm_by_bic(const Eigen::Ref<const MatrixXd>& X, int min_k, int max_k, const GmmOptions& options,
                               int threads) {
  if (min_k < 1 || max_k < min_k || max_k > kMaxGmrComponents)
    throw InvalidArgument(
        cat("GMM: need 1 <= min components <= max components <= ", kMaxGmrComponents, ", got ", min_k, " and ", max_k));
  BicSelection s;
  s.min_k = min_k;
  // Each K is an independent fit (its own seeds): in parallel, each into its own slot, then the choice in
  // order of K (ties to the smaller, as a sequential loop).
  const int count = static_cast<int>(std::min<Index>(max_k, X.rows())) - min_k + 1;
  std::vector<Gmm> fits(static_cast<size_t>(std::max(count, 0)));
  parallel_for(count, threads, [&](int j) {
    GmmOptions o = options;
    o.components = min_k + j;
    fits[static_cast<size_t>(j)] = fit_gmm(X, o);
  });
  double best = std::numeric_limits<double>::infinity();
  for (Gmm& g : fits) {
    const double b = -2 * g.log_likelihood + g.parameter_count() * std::log(static_cast<double>(X.rows()));
    s.bic.push_back(b);
    if (b < best) best = b, s.best = std::move(g);
  }
  return s;
}

}  // namespace lspbd
