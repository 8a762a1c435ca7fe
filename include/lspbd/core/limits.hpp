#pragma once
// Sizes fixed at compile time so that the real-time paths can keep their scratch on the stack.
#include <Eigen/Core>

namespace lspbd {

//! Limit: the largest state a model may have (positions, or positions and velocities), so that a query can shift
//! it into the goal frame on the stack. 64 = a 32-D second-order DS.
inline constexpr Eigen::Index kMaxStateDim = 64;

}  // namespace lspbd
