#pragma once
// Choosing sigma and C from the training data alone: leave-one-demonstration-out cross-validation
// (closed form or refits, see block_residuals) over a geometric grid that grows past its edge when the
// best point lies on it, so the choice is never an artefact of where the grid stopped. The default search
// (GridStrategy::Refine) scores the whole grid on a subsample of each demonstration, then exactly only
// around the subsample's best (docs/design.md, "Model selection: screen, then exact").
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

//! Which grid points are scored on the full data. Grid: every point of the (extended) grid. Refine: the
//! whole grid is first scored on a screen, every k-th sample of each block (C scaled by the sample ratio,
//! as the data term of eq. 3 sums over samples); then, from each local minimum of the screen within
//! screen_margin of its best, the full data (above descent_samples: a finer subsample) scores the point
//! and its 8 grid neighbours and moves to the
//! best of them until the point is the best of its own 3 x 3 neighbourhood: an exact local minimum of the
//! same (extended) grid. The lowest of these is chosen, found with 9 to 20 exact points instead of 40 to
//! 70. Refine is Grid when there are at most screen_samples samples, when the screen would keep more than
//! two thirds of them (blocks of one sample: leave-one-out), or when nothing near its minima could be fitted.
enum class GridStrategy { Grid, Refine };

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
  GridStrategy search = GridStrategy::Refine;  //!< the whole grid exactly, or a screen then exactly near its best
  //! Refine: the screen keeps every k-th sample of each block, k the smallest that leaves at most this many.
  int screen_samples = 400;
  //! Refine: the screen's local minima scoring within this share above its best are each checked exactly
  //! (the screen ranks near-equal minima of different sigma and C wrongly now and then).
  double screen_margin = 0.05;
  //! Refine, many samples: above this many, the descents too score a subsample, every k-th sample of each
  //! block (k the smallest leaving at most this many; C scaled as the screen's), so that a point costs
  //! at most about 0.3 Gflop (the closed form's 2 N^3 / 3 at N = 600, run at its measured 1.8x) however long
  //! the demonstrations are; the caller's fit at the chosen point is then the only one on the full data. The screen is
  //! a subsample of that subsample. 0: the descents on the full data. Keep it above screen_samples.
  int descent_samples = 600;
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
  int screen_stride = 1;          //!< Refine: the screen's k; 1 when no screen ran (Grid, or too few samples)
  //! Refine: the descents' k (descent_samples); 1 when they scored the full data. Above 1, `points` and
  //! best_score are leave-one-block-out errors on that subsample (at the full data's C), not on all samples.
  int descent_stride = 1;
  //! Refine: the screen's points, at the full grid's C (their scores are on the subsample, not comparable
  //! to `points`); empty under Grid.
  std::vector<GridPoint> screen;
};

//! Scores (sigma, C) grid points by leave-one-block-out residuals (block[i] = demo of sample i), every
//! point (GridStrategy::Grid) or the screen's neighbourhood (Refine), and returns the lowest exact score.
//! Deterministic whatever the thread count. Throws InvalidArgument on an empty grid or bad data,
//! NumericalError when no grid point could be fitted.
[[nodiscard]] GridSearchResult select_by_block_cv(const Eigen::Ref<const Eigen::MatrixXd>& X,
                                                  const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                                  const std::vector<int>& block, const GridSearchOptions& options);

}  // namespace lspbd
