#pragma once
// k-means++ seeding (Arthur & Vassilvitskii 2007), shared by the Nystrom landmarks and the GMM start.
#include <Eigen/Core>
#include <random>
#include <vector>

namespace lspbd::detail {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// k-means++ seeding: the first landmark uniformly, each next one with probability proportional to the
// squared distance to the nearest landmark so far. Duplicated inputs are never picked twice.
inline std::vector<Index> kmeanspp(const Eigen::Ref<const MatrixXd>& X, Index m, unsigned seed) {
  std::mt19937_64 rng(seed);
  const Index n = X.rows();
  std::vector<Index> chosen;
  chosen.push_back(std::uniform_int_distribution<Index>(0, n - 1)(rng));
  VectorXd d2 = (X.rowwise() - X.row(chosen[0])).rowwise().squaredNorm();
  while (static_cast<Index>(chosen.size()) < m) {
    const double total = d2.sum();
    if (!(total > 0)) break;  // every input is a landmark already
    double r = std::uniform_real_distribution<double>(0.0, total)(rng);
    Index pick = n - 1;
    for (Index i = 0; i < n; ++i) {
      r -= d2(i);
      if (r <= 0 && d2(i) > 0) {
        pick = i;
        break;
      }
    }
    if (d2(pick) <= 0) break;
    chosen.push_back(pick);
    d2 = d2.cwiseMin((X.rowwise() - X.row(pick)).rowwise().squaredNorm());
  }
  return chosen;
}

}  // namespace lspbd::detail
