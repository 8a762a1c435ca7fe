// The vectorised exp and the fused kernel-row query (src/detail/vexp.hpp, kernel_row.hpp) against the
// plain formula: std::exp one value at a time, and eq. 4 summed sample by sample.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "core/detail/vexp.hpp"
#include "lspbd/learn/lssvm.hpp"

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Distance in units in the last place between two non-negative doubles (adjacent doubles differ by 1).
std::int64_t ulps(double a, double b) {
  return std::abs(std::bit_cast<std::int64_t>(a) - std::bit_cast<std::int64_t>(b));
}

std::vector<double> exp_of(std::vector<double> v) {
  lspbd::detail::exp_in_place(v.data(), static_cast<Index>(v.size()));
  return v;
}

}  // namespace

TEST(VectorisedExp, WithinTwoUlpOfStdExpOverTheKernelsRange) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wide(-745.0, 0.0), exponent(-300.0, 1.0);
  std::vector<double> x;
  for (int i = 0; i < 1000000; ++i) x.push_back(wide(rng));
  for (int i = 0; i < 200000; ++i) x.push_back(-std::pow(10.0, exponent(rng)));  // tiny |x|: e^x near 1
  for (int i = 0; i < 200000; ++i) x.push_back(-708.0 - 37.0 * (i / 200000.0));  // the subnormal results
  const std::vector<double> y = exp_of(x);
  std::int64_t worst = 0;
  double worst_x = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const std::int64_t u = ulps(y[i], std::exp(x[i]));
    if (u > worst) worst = u, worst_x = x[i];
  }
  EXPECT_LE(worst, 2) << "at x = " << worst_x;
}

TEST(VectorisedExp, EdgesMatchStdExp) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> x = {0.0,           -0.0,   -1e-320, -0.34657359, 0.34657359, -708.0,
                                 -708.39641853, -709.0, -744.44, -745.1,      -745.13,    -745.2,
                                 -746.0,        -1e300, -inf,    1.0,         300.0,      709.0};
  const std::vector<double> y = exp_of(x);
  for (size_t i = 0; i < x.size(); ++i) {
    const double e = std::exp(x[i]);
    if (e == 0.0) {
      EXPECT_EQ(y[i], 0.0) << "x = " << x[i];
    } else {
      EXPECT_LE(ulps(y[i], e), 2) << "x = " << x[i] << ": " << y[i] << " vs " << e;
    }
  }
  const std::vector<double> nan = exp_of({std::nan(""), -1.0, std::nan(""), -2.0});
  EXPECT_TRUE(std::isnan(nan[0]) && std::isnan(nan[2]));
  EXPECT_DOUBLE_EQ(nan[1], std::exp(-1.0));
}

// Every (d, m) the query dispatches on, and others; sample counts with and without a ragged tail of
// fewer than four; queries near the data and so far away that every kernel value is subnormal or zero.
TEST(KernelRow, QueryWithinOneInATrillionOfThePlainFormula) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  double worst = 0;
  for (Index d : {1, 2, 3, 4, 5, 6, 7, 9})
    for (Index m : {1, 2, 3, 4, 6, 8, 9, 17})
      for (Index n : {1, 3, 4, 5, 37, 301}) {
        MatrixXd S(n, d), A(n, m);
        for (Index i = 0; i < S.size(); ++i) S.data()[i] = 3.0 * normal(rng);
        for (Index i = 0; i < A.size(); ++i) A.data()[i] = 100.0 * normal(rng);  // signs mixed: sums cancel
        VectorXd b(m);
        for (Index c = 0; c < m; ++c) b(c) = normal(rng);
        const double sigma = 0.5 + std::abs(normal(rng));
        const lspbd::Lssvm model = lspbd::Lssvm::from_parts({sigma, 1.0}, S, A, b);
        for (double spread : {0.5, 3.0, 30.0, 1e3}) {
          VectorXd x(d), out(m);
          for (Index r = 0; r < d; ++r) x(r) = spread * normal(rng);
          model.predict(x, out);
          for (Index c = 0; c < m; ++c) {
            double plain = b(c), scale = std::abs(b(c));  // scale: the sum of the terms' magnitudes
            for (Index j = 0; j < n; ++j) {
              const double term = A(j, c) * std::exp(-(S.row(j).transpose() - x).squaredNorm() / (sigma * sigma));
              plain += term;
              scale += std::abs(term);
            }
            const double rel = std::abs(out(c) - plain) / scale;
            worst = std::max(worst, rel);
            ASSERT_LE(rel, 1e-12) << "d=" << d << " m=" << m << " n=" << n << " spread=" << spread;
          }
        }
      }
  EXPECT_LT(worst, 1e-14);  // in fact a few ulps: the order of the additions is all that differs
}
