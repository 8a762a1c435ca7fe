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
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor P = path, Q = reference;
  const Index d = P.cols(), segments = std::max<Index>(Q.rows() - 1, 1);
  // Each segment's bounding sphere (its midpoint, half its length): a segment whose sphere lies farther from
  // the point than the closest distance found so far cannot hold the closest point, and is skipped.
  RowMajor mid(segments, d);
  std::vector<double> half(static_cast<size_t>(segments)), len2(static_cast<size_t>(segments));
  for (Index j = 0; j < segments; ++j) {
    const Index next = std::min(j + 1, Q.rows() - 1);
    mid.row(j) = 0.5 * (Q.row(j) + Q.row(next));
    len2[static_cast<size_t>(j)] = (Q.row(next) - Q.row(j)).squaredNorm();
    half[static_cast<size_t>(j)] = 0.5 * std::sqrt(len2[static_cast<size_t>(j)]);
  }
  auto to_segment = [&](const double* p, Index j) {
    const double* a = Q.row(j).data();
    const double* b = Q.row(std::min(j + 1, Q.rows() - 1)).data();
    double dot = 0;
    for (Index k = 0; k < d; ++k) dot += (p[k] - a[k]) * (b[k] - a[k]);
    const double l2 = len2[static_cast<size_t>(j)];
    const double u = l2 > 0 ? std::clamp(dot / l2, 0.0, 1.0) : 0.0;
    double s2 = 0;
    for (Index k = 0; k < d; ++k) {
      const double e = p[k] - a[k] - u * (b[k] - a[k]);
      s2 += e * e;
    }
    return s2;
  };
  double sum = 0;
  Index last = 0;  // the previous point's closest segment: consecutive points are near each other
  for (Index i = 0; i < P.rows(); ++i) {
    const double* p = P.row(i).data();
    double best = to_segment(p, last);
    Index at = last;
    for (Index j = 0; j < segments; ++j) {
      const double* m = mid.row(j).data();
      double c2 = 0;
      for (Index k = 0; k < d; ++k) c2 += (p[k] - m[k]) * (p[k] - m[k]);
      const double reach = std::sqrt(best) + half[static_cast<size_t>(j)];
      if (c2 > reach * reach) continue;
      const double s2 = to_segment(p, j);
      if (s2 < best) best = s2, at = j;
    }
    last = at;
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(P.rows());
}

}  // namespace lspbd
