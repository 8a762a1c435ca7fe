#pragma once
// How close a reproduction is to a demonstration (the LASA protocol's metrics, general for any task): velocity
// RMSE and direction error at the demonstrations' samples, dynamic time warping distance and swept error area
// between trajectories. Each is tested against a hand-computed case.
#include <Eigen/Core>

namespace lspbd {

//! Mean over samples of sqrt(mean over dims of (pred_i - ref_i)^2). Rows are samples.
[[nodiscard]] double velocity_rmse(const Eigen::Ref<const Eigen::MatrixXd>& pred,
                                   const Eigen::Ref<const Eigen::MatrixXd>& ref);
//! e_dot: mean over samples of |1 - cos angle(pred_i, ref_i)|; samples where either vector is zero (the
//! demos' last sample, exactly at rest) have no angle and are skipped.
[[nodiscard]] double velocity_direction_error(const Eigen::Ref<const Eigen::MatrixXd>& pred,
                                              const Eigen::Ref<const Eigen::MatrixXd>& ref);
//! Dynamic time warping distance: the sum of Euclidean point distances along the optimal warping path
//! (steps (1,0), (0,1), (1,1); no window). O(n m) time, O(m) memory.
[[nodiscard]] double dtw_distance(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                  const Eigen::Ref<const Eigen::MatrixXd>& b);
//! Swept error area: sum over k of the area of the quadrilateral a_k, a_{k+1}, b_{k+1}, b_k (as two
//! triangles, so it is defined in any dimension). Both have the same number of rows.
[[nodiscard]] double swept_error_area(const Eigen::Ref<const Eigen::MatrixXd>& a,
                                      const Eigen::Ref<const Eigen::MatrixXd>& b);

//! Mean over the rows of `path` of the distance to the polyline through the rows of `reference` (its nearest
//! point on any segment): how far a reproduction strays from a demonstration, whatever their timing. Both
//! non-empty, same columns; O(n m).
[[nodiscard]] double mean_closest_point_distance(const Eigen::Ref<const Eigen::MatrixXd>& path,
                                                 const Eigen::Ref<const Eigen::MatrixXd>& reference);

}  // namespace lspbd
