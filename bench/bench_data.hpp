#pragma once
// Benchmark data: samples along smooth 3-D curves with their velocities, as a second-order DS sees them:
// inputs [x, xdot] (6-D), outputs [xdot, xddot] (6). Deterministic for a given N.
#include <Eigen/Core>
#include <cmath>
#include <random>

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

// Five noisy 3-D minimum-jerk reaches to one goal, each curved by its own via point, as
// tests/cli/make_reaches.py makes them (starts 200-350 mm away), `samples` samples each at 100 Hz (the
// reach fills the demo) with 0.02 mm of sensor noise: 5 (samples - 1) first-order training pairs.
// Deterministic.
inline Demonstrations noisy_reaches(int samples) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d goal(400.0, -100.0, 250.0), lo(-350, -150, -100), hi(-200, 150, 150);
  Demonstrations d;
  d.names = {"x", "y", "z"};
  for (int k = 0; k < 5; ++k) {
    Eigen::Vector3d start, end, via;
    for (int j = 0; j < 3; ++j) {
      start(j) = goal(j) + lo(j) + (hi(j) - lo(j)) * u(rng);
      end(j) = goal(j) + gauss(rng);
    }
    for (int j = 0; j < 3; ++j) via(j) = (start(j) + end(j)) / 2 + 40.0 * gauss(rng);
    Demonstration demo;
    demo.id = k + 1;
    demo.t = Eigen::VectorXd::LinSpaced(samples, 0.0, 0.01 * (samples - 1));
    demo.x.resize(samples, 3);
    for (int i = 0; i < samples; ++i) {
      const double s = static_cast<double>(i) / (samples - 1);
      const double p = s * s * s * (10 - 15 * s + 6 * s * s), bump = 16 * p * p * (1 - p) * (1 - p);
      for (int j = 0; j < 3; ++j)
        demo.x(i, j) =
            start(j) + p * (end(j) - start(j)) + bump * (via(j) - (start(j) + end(j)) / 2) + 0.02 * gauss(rng);
    }
    d.demos.push_back(demo);
  }
  return d;
}

}  // namespace lspbd::bench
