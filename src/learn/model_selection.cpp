#include "lspbd/learn/model_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "core/detail/format.hpp"
#include "core/detail/lapack.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;

const std::vector<double>& default_sigma_factors() {
  static const std::vector<double> f = {0.01, 0.02, 0.04, 0.08, 0.16, 0.32, 0.64};
  return f;
}

const std::vector<double>& default_Cs() {
  static const std::vector<double> c = {1, 10, 100, 1e3, 1e4, 1e5};
  return c;
}

std::vector<double> geometric_grid(double lo, double hi, int count) {
  if (!(lo > 0 && hi >= lo && std::isfinite(hi)) || count < 1)
    throw InvalidArgument(
        cat("geometric grid: need 0 < lo <= hi and count >= 1, got lo=", lo, ", hi=", hi, ", count=", count));
  std::vector<double> g(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i)
    g[static_cast<size_t>(i)] = count == 1 ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / (count - 1));
  return g;
}

namespace {

bool increasing(const std::vector<double>& v) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0 && std::isfinite(v[i])) || (i > 0 && !(v[i] > v[i - 1]))) return false;
  return !v.empty();
}

// One step beyond the end of an axis, with the ratio of its last (or first) two values.
double beyond(const std::vector<double>& v, bool upper) {
  if (v.size() < 2) return upper ? v.back() * 10 : v.front() / 10;
  return upper ? v.back() * (v.back() / v[v.size() - 2]) : v.front() / (v[1] / v[0]);
}

// Cost estimates in units of one Cholesky factorisation of the N x N system (N^3 / 3 flops), with factors
// measured by bench BM_GridCv (N = 1500, 2 cores, bench/README.md): the closed form runs at about 1.8x its
// flop count, the eigendecomposition (LAPACK dsyevd) costs about 14 factorisations (Eigen's one-core solver
// about three times that) and the work per C about 2x its flop count.
double per_point_cost(const std::vector<double>& sizes, double n) {
  double closed = 2 * n * n * n / 3, refit = 0;  // the flops of block_residuals' two ways
  for (double b : sizes) {
    closed += n * b * b;
    refit += (n - b) * (n - b) * (n - b) / 3;
  }
  return std::min(1.8 * closed, refit) / (n * n * n / 3);
}

double shared_eigen_cost(const std::vector<double>& sizes, double n, double outputs, int count) {
  // Inside lspbd's own parallel loops the decomposition runs on Eigen's solver (see block_residuals_for_each_C).
  const double eig = detail::lapack_available() && !in_parallel_for() ? 14.0 : 40.0;
  double per_c = 2 * n * n * (outputs + 1);
  for (double b : sizes) per_c += n * b * b / 2;
  return eig + count * 2 * per_c / (n * n * n / 3);
}

}  // namespace

GridSearchResult select_by_block_cv(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                    const Eigen::Ref<const Eigen::MatrixXd>& Y, const std::vector<int>& block,
                                    const GridSearchOptions& options) {
  if (!increasing(options.sigmas) || !increasing(options.Cs))
    throw InvalidArgument("grid search: sigmas and Cs must be non-empty, positive and increasing");
  std::vector<double> sigmas = options.sigmas, Cs = options.Cs;
  std::map<std::pair<double, double>, GridPoint> done;
  std::vector<double> sizes;  // samples per block
  {
    std::map<int, double> count;
    for (int b : block) count[b] += 1;
    for (const auto& [label, c] : count) sizes.push_back(c);
  }
  const double n = static_cast<double>(X.rows());
  auto evaluate_missing = [&] {
    std::vector<GridPoint> todo;
    for (double s : sigmas) {
      std::vector<double> missing;
      for (double c : Cs)
        if (!done.count({s, c})) missing.push_back(c);
      if (missing.empty()) continue;
      const int k = static_cast<int>(missing.size());
      const bool shared = options.method == GridCv::SharedEigen ||
                          (options.method == GridCv::Auto && shared_eigen_cost(sizes, n, static_cast<double>(Y.cols()),
                                                                               k) < k * per_point_cost(sizes, n));
      if (!shared) {
        for (double c : missing) todo.push_back({LssvmParams{s, c, options.bias}, 0.0, {}});
        continue;
      }
      // One sigma at a time: the eigendecomposition uses the BLAS's threads, the C values lspbd's.
      std::vector<GridPoint> points;
      for (double c : missing) points.push_back({LssvmParams{s, c, options.bias}, 0.0, {}});
      try {
        const BlockResidualsForEachC r =
            block_residuals_for_each_C(X, Y, block, s, missing, options.bias, options.threads);
        for (size_t i = 0; i < points.size(); ++i) {
          points[i].error = r.errors[i];
          points[i].score = r.errors[i].empty() ? rms(r.residuals[i]) : std::numeric_limits<double>::infinity();
        }
      } catch (const NumericalError& e) {
        for (auto& p : points) p.score = std::numeric_limits<double>::infinity(), p.error = e.what();
      }
      for (auto& p : points) done[{p.params.sigma, p.params.C}] = std::move(p);
    }
    parallel_for(static_cast<int>(todo.size()), options.threads, [&](int i) {
      GridPoint& p = todo[static_cast<size_t>(i)];
      try {
        p.score = rms(block_residuals(X, Y, block, p.params));
      } catch (const NumericalError& e) {
        p.score = std::numeric_limits<double>::infinity();
        p.error = e.what();
      }
    });
    for (auto& p : todo) done[{p.params.sigma, p.params.C}] = std::move(p);
  };
  GridSearchResult r;
  for (int round = 0;; ++round) {
    evaluate_missing();
    const GridPoint* best = nullptr;
    for (double s : sigmas)
      for (double c : Cs) {
        const GridPoint& p = done.at({s, c});
        if (std::isfinite(p.score) && (!best || p.score < best->score)) best = &p;
      }
    if (!best) {
      const auto& any = done.begin()->second;
      throw NumericalError(cat("grid search: no grid point could be fitted (e.g. sigma=", any.params.sigma,
                               ", C=", any.params.C, ": ", any.error, ")"));
    }
    r.best = best->params;
    r.best_score = best->score;
    const bool s_lo = best->params.sigma == sigmas.front() && sigmas.size() > 1;
    const bool s_hi = best->params.sigma == sigmas.back() && sigmas.size() > 1;
    const bool c_lo = best->params.C == Cs.front() && Cs.size() > 1;
    const bool c_hi = best->params.C == Cs.back() && Cs.size() > 1;
    r.on_edge = s_lo || s_hi || c_lo || c_hi;
    if (!r.on_edge || round >= options.max_extensions) break;
    if (s_lo) sigmas.insert(sigmas.begin(), beyond(sigmas, false));
    if (s_hi) sigmas.push_back(beyond(sigmas, true));
    if (c_lo) Cs.insert(Cs.begin(), beyond(Cs, false));
    if (c_hi) Cs.push_back(beyond(Cs, true));
  }
  for (auto& [key, p] : done) r.points.push_back(p);
  return r;
}

}  // namespace lspbd
