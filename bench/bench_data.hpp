#pragma once
// Benchmark data: samples along smooth 3-D curves with their velocities, as a second-order DS sees them:
// inputs [x, xdot] (6-D), outputs [xdot, xddot] (6). Deterministic for a given N.
#include <Eigen/Core>
#include <cmath>

#include "lspbd/io/demonstrations.hpp"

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

// 4 demos of 500 samples at 100 Hz along smooth 3-D curves ending at rest near the origin: ds1 and ds2
// then have about 2000 training pairs.
inline Demonstrations bench_demos() {
  Demonstrations d;
  d.names = {"x", "y", "z"};
  for (int c = 0; c < 4; ++c) {
    Demonstration demo;
    demo.id = c;
    demo.t = Eigen::VectorXd::LinSpaced(502, 0.0, 5.01);
    demo.x.resize(502, 3);
    for (int i = 0; i < 502; ++i) {
      const double s = 1.0 - demo.t(i) / 5.01, a = 300.0 + 40.0 * c;
      demo.x.row(i) << a * s * std::cos(2.0 * s + 0.7 * c), a * s * std::sin(2.0 * s + 0.7 * c), 200.0 * s * s;
    }
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace lspbd::bench
