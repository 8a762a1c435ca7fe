#pragma once
// Benchmark data: samples along smooth 3-D curves with their velocities, as a second-order DS sees them:
// inputs [x, xdot] (6-D), outputs [xdot, xddot] (6). Deterministic for a given N.
#include <Eigen/Core>
#include <cmath>

namespace lspbd::bench {

struct Pairs {
  Eigen::MatrixXd X;  // N x 6
  Eigen::MatrixXd Y;  // N x 6
};

inline Pairs smooth_curves(Eigen::Index n, int curves = 4) {
  Pairs p{Eigen::MatrixXd(n, 6), Eigen::MatrixXd(n, 6)};
  const Eigen::Index per = (n + curves - 1) / curves;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int c = static_cast<int>(i / per);
    const double t = 10.0 * static_cast<double>(i % per) / static_cast<double>(per);  // s
    const double w = 0.3 + 0.05 * c, ph = 0.7 * c, a = 300.0 + 40.0 * c;              // mm
    const Eigen::Vector3d x(a * std::cos(w * t + ph), a * std::sin(w * t + ph), 50.0 * t - 250.0);
    const Eigen::Vector3d v(-a * w * std::sin(w * t + ph), a * w * std::cos(w * t + ph), 50.0);
    const Eigen::Vector3d acc(-a * w * w * std::cos(w * t + ph), -a * w * w * std::sin(w * t + ph), 0.0);
    p.X.row(i) << x.transpose(), v.transpose();
    p.Y.row(i) << v.transpose(), acc.transpose();
  }
  return p;
}

}  // namespace lspbd::bench
