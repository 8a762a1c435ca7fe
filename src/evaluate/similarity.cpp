#include "lspbd/evaluate/similarity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
void same_shape(const Eigen::Ref<const MatrixXd>& a, const Eigen::Ref<const MatrixXd>& b, const char* what) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw InvalidArgument(
        cat(what, ": ", a.rows(), "x", a.cols(), " and ", b.rows(), "x", b.cols(), " differ in shape"));
  if (a.rows() == 0) throw InvalidArgument(cat(what, ": no samples"));
}
}  // namespace

double velocity_rmse(const Eigen::Ref<const MatrixXd>& pred, const Eigen::Ref<const MatrixXd>& ref) {
  same_shape(pred, ref, "velocity RMSE");
  return ((pred - ref).rowwise().squaredNorm().array() / static_cast<double>(pred.cols())).sqrt().mean();
}

double velocity_direction_error(const Eigen::Ref<const MatrixXd>& pred, const Eigen::Ref<const MatrixXd>& ref) {
  same_shape(pred, ref, "e_dot");
  double sum = 0;
  Index n = 0;
  for (Index i = 0; i < pred.rows(); ++i) {
    const double np = pred.row(i).norm(), nr = ref.row(i).norm();
    if (!(np > 0) || !(nr > 0)) continue;
    sum += std::abs(1 - pred.row(i).dot(ref.row(i)) / (np * nr));
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

double dtw_distance(const Eigen::Ref<const MatrixXd>& a, const Eigen::Ref<const MatrixXd>& b) {
  if (a.rows() == 0 || b.rows() == 0 || a.cols() != b.cols())
    throw InvalidArgument(cat("DTW: sequences of ", a.rows(), "x", a.cols(), " and ", b.rows(), "x", b.cols(),
                              " (need rows and equal columns)"));
  const Index m = b.rows();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> prev(static_cast<size_t>(m), inf), cur(static_cast<size_t>(m));
  for (Index i = 0; i < a.rows(); ++i) {
    for (Index j = 0; j < m; ++j) {
      const double c = (a.row(i) - b.row(j)).norm();
      double best;
      if (i == 0 && j == 0)
        best = 0;
      else {
        best = inf;
        if (i > 0) best = std::min(best, prev[static_cast<size_t>(j)]);
        if (j > 0) best = std::min(best, cur[static_cast<size_t>(j - 1)]);
        if (i > 0 && j > 0) best = std::min(best, prev[static_cast<size_t>(j - 1)]);
      }
      cur[static_cast<size_t>(j)] = c + best;
    }
    std::swap(prev, cur);
  }
  return prev[static_cast<size_t>(m - 1)];
}

namespace {
double triangle_area(const VectorXd& p, const VectorXd& q, const VectorXd& r) {
  const VectorXd u = q - p, v = r - p;
  return 0.5 * std::sqrt(std::max(0.0, u.squaredNorm() * v.squaredNorm() - std::pow(u.dot(v), 2)));
}
}  // namespace

double swept_error_area(const Eigen::Ref<const MatrixXd>& a, const Eigen::Ref<const MatrixXd>& b) {
  same_shape(a, b, "swept error area");
  double area = 0;
  for (Index k = 0; k + 1 < a.rows(); ++k) {
    const VectorXd a0 = a.row(k).transpose(), a1 = a.row(k + 1).transpose(), b0 = b.row(k).transpose(),
                   b1 = b.row(k + 1).transpose();
    area += triangle_area(a0, a1, b1) + triangle_area(a0, b1, b0);
  }
  return area;
}

double mean_closest_point_distance(const Eigen::Ref<const MatrixXd>& path, const Eigen::Ref<const MatrixXd>& reference) {
  if (path.rows() == 0 || reference.rows() == 0 || path.cols() != reference.cols())
    throw InvalidArgument(cat("closest-point distance: need non-empty paths of the same dimension, got ", path.rows(),
                              "x", path.cols(), " and ", reference.rows(), "x", reference.cols()));
  double sum = 0;
  for (Eigen::Index i = 0; i < path.rows(); ++i) {
    double best = (path.row(i) - reference.row(0)).squaredNorm();
    for (Eigen::Index j = 0; j + 1 < reference.rows(); ++j) {
      const auto seg = reference.row(j + 1) - reference.row(j);  // an expression: nothing allocated
      const double len2 = seg.squaredNorm();
      const double u = len2 > 0 ? std::clamp((path.row(i) - reference.row(j)).dot(seg) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (path.row(i) - reference.row(j) - u * seg).squaredNorm());
    }
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(path.rows());
}

}  // namespace lspbd
