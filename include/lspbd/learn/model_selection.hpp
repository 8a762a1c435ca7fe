#pragma once
// Choosing sigma and C from the training data alone: leave-one-demonstration-out cross-validation
// (closed form or refits, see block_residuals) over a geometric grid that grows past its edge when the
// best point lies on it, so the choice is never an artefact of where the grid stopped.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "lspbd/learn/lssvm.hpp"

namespace lspbd {

//! The one default grid of sigma x C for every trainer that chooses them itself (LS-SVM formalisms without
//! --sigma/--C, the stabilised DS, the LASA benchmark): sigma as factors of the demos' extent (their largest
//! distance from the goal), 1% to 64% doubling, and C from 1 to 1e5 by decades; the search grows past an edge.
[[nodiscard]] const std::vector<double>& default_sigma_factors();
[[nodiscard]] const std::vector<double>& default_Cs();

//! `count` values from lo to hi, evenly spaced in log scale (count >= 1; lo, hi > 0).
[[nodiscard]] std::vector<double> geometric_grid(double lo, double hi, int count);

//! How a grid's leave-one-block-out errors are computed. PerPoint: block_residuals at every point (refits
//! or the closed form, whichever costs fewer flops). SharedEigen: one eigendecomposition per sigma serves
//! every C (block_residuals_for_each_C). Auto: SharedEigen for a sigma when its estimated cost, about 14
//! Cholesky factorisations plus a little per C, is below PerPoint's for the C values it has to evaluate:
//! leave-one-out (many small blocks) takes it, a few demonstrations with under ~15 C values do not.
enum class GridCv { Auto, PerPoint, SharedEigen };

//! The grid and the rule.
struct GridSearchOptions {
  std::vector<double> sigmas;  //!< candidate kernel widths, increasing
  std::vector<double> Cs;      //!< candidate penalties, increasing
  bool bias = true;            //!< fit with the bias of eq. 5 (see LssvmParams::bias)
  //! When the best point is on the grid's edge, extend that axis by one more step of the same ratio,
  //! at most this many times per side.
  int max_extensions = 3;
  int threads = 0;  //!< worker threads; 0 = every core
  GridCv method = GridCv::Auto;
};

//! One grid point's leave-one-demonstration-out error (RMS over samples and outputs).
struct GridPoint {
  LssvmParams params;
  double score = 0;   //!< +inf when the fit failed numerically
  std::string error;  //!< why it failed, empty otherwise
};

struct GridSearchResult {
  LssvmParams best;
  double best_score = 0;
  std::vector<GridPoint> points;  //!< every evaluated point
  bool on_edge = false;           //!< the best point still lies on the (extended) grid's edge
};

//! Evaluates every (sigma, C) of the grid by leave-one-block-out residuals (block[i] = demo of sample i)
//! and returns the lowest. Deterministic whatever the thread count. Throws InvalidArgument on an empty
//! grid or bad data, NumericalError when no grid point could be fitted.
[[nodiscard]] GridSearchResult select_by_block_cv(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                                  const std::vector<int>& block, const GridSearchOptions& options);

}  // namespace lspbd
