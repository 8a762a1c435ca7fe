#pragma once
// One column of a Gaussian kernel matrix (eq. 6), the single place lspbd fills kernel matrices from:
// out(i) = exp(-g |A(first + i, :) - B(j, :)|^2) for the rows of A from `first` on, g = 1 / sigma^2.
// Column-wise, so every loop runs down contiguous memory (A and the result are column-major).
// Differences, not |a|^2 - 2ab + |b|^2: the expanded form loses digits for nearby points.
#include <Eigen/Core>
#include <cassert>

#include "core/detail/vexp.hpp"

namespace lspbd::detail {

inline void kernel_column(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Index first,
                          const Eigen::Ref<const Eigen::MatrixXd>& B, Eigen::Index j, double g,
                          Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = A.rows() - first;
  assert(out.innerStride() == 1 && out.size() == n);
  out.array() = (A.col(0).tail(n).array() - B(j, 0)).square();
  for (Eigen::Index r = 1; r < A.cols(); ++r) out.array() += (A.col(r).tail(n).array() - B(j, r)).square();
  out.array() *= -g;
  exp_in_place(out.data(), n);  // out is a contiguous column (asserted)
}

}  // namespace lspbd::detail
