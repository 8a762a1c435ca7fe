#pragma once
// Matrix comparison that names the worst entry (in the spirit of Drake's CompareMatrices).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <sstream>

namespace lspbd::test {

//! |a - b| <= atol + rtol * |b| entrywise; on failure names the worst entry.
inline ::testing::AssertionResult near(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                       const Eigen::Ref<const Eigen::MatrixXd>& b, double atol, double rtol = 0) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x"
                                         << b.cols();
  double worst = -INFINITY;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index c = 0; c < a.cols(); ++c)
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      const double excess = std::abs(a(r, c) - b(r, c)) - (atol + rtol * std::abs(b(r, c)));
      if (!(excess <= worst) || std::isnan(a(r, c))) {
        worst = std::isnan(a(r, c)) ? INFINITY : excess;
        wr = r;
        wc = c;
      }
    }
  if (worst <= 0) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << "worst entry (" << wr << ", " << wc << "): " << a(wr, wc) << " vs " << b(wr, wc) << ", |diff| "
     << std::abs(a(wr, wc) - b(wr, wc)) << " > atol " << atol << " + rtol " << rtol << " * |b|";
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace lspbd::test
