#pragma once
// The checks every LS-SVM fit makes on its parameters and data (lssvm.cpp, nystrom.cpp).
#include <Eigen/Core>

#include "lspbd/learn/lssvm.hpp"

namespace lspbd::detail {

// Beyond these magnitudes sigma^2, 1/C or a squared distance overflows or underflows a double.
inline constexpr double kMaxMagnitude = 1e150;

//! Throws InvalidArgument unless sigma and C are finite, > 0 and within 1e-150..1e150.
void check_params(const LssvmParams& p);
//! Throws InvalidArgument unless X and Y have the same rows (>= 2), columns, and finite values below 1e150.
void check_data(const Eigen::Ref<const Eigen::MatrixXd>& X, const Eigen::Ref<const Eigen::MatrixXd>& Y);

}  // namespace lspbd::detail
