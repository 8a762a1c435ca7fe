#pragma once
// Shared by the LASA run (src/benchmark/lasa.cpp) and its reports (lasa_report.cpp): the demos stacked,
// the enlarged box of the grid starts, and the grid over it.
#include <Eigen/Core>
#include <vector>

#include "lspbd/benchmark/lasa.hpp"

namespace lspbd::detail {

//! Every demo's positions (or recorded velocities) one under the other.
Eigen::MatrixXd stack(const Demonstrations& d, bool velocities);

struct Box {
  Eigen::VectorXd lo, hi;
};
//! The train and test demos' bounding box, enlarged by `margin` (half each side).
Box enlarged_box(const LasaShape& s, double margin);
//! n points per axis over the box (the middle for n = 1).
std::vector<Eigen::VectorXd> grid_points(const Box& b, int n);

//! Trains `m.method` on the shape's training demos with the stated rules (src/benchmark/lasa_methods.cpp);
//! `done` are the methods already run on this shape, whose fits a later method reuses.
void train_lasa_method(MethodResult& m, const LasaShape& s, const LasaOptions& o,
                       const std::vector<MethodResult>& done);

}  // namespace lspbd::detail
