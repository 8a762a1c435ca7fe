#include "lspbd/io/kinesthetic.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Vector3d;

namespace {

// Centripetal Catmull-Rom through the points (no overshoot loops), densely sampled.
std::vector<Vector3d> smooth_path(const std::vector<Vector3d>& p) {
  std::vector<Vector3d> out;
  const size_t n = p.size();
  auto at = [&](long i) { return p[static_cast<size_t>(std::clamp(i, 0L, static_cast<long>(n) - 1))]; };
  constexpr int kPerSegment = 400;
  for (long i = 0; i + 1 < static_cast<long>(n); ++i) {
    Vector3d P0 = at(i - 1), P1 = at(i), P2 = at(i + 1), P3 = at(i + 2);
    if (i == 0) P0 = P1 - (P2 - P1);
    if (i + 2 >= static_cast<long>(n)) P3 = P2 + (P2 - P1);
    auto knot = [](double t, const Vector3d& a, const Vector3d& b) {
      return t + std::sqrt(std::max((b - a).norm(), 1e-9));
    };
    const double t0 = 0, t1 = knot(t0, P0, P1), t2 = knot(t1, P1, P2), t3 = knot(t2, P2, P3);
    for (int k = 0; k < kPerSegment; ++k) {
      const double t = t1 + (t2 - t1) * k / kPerSegment;
      const Vector3d A1 = (t1 - t) / (t1 - t0) * P0 + (t - t0) / (t1 - t0) * P1;
      const Vector3d A2 = (t2 - t) / (t2 - t1) * P1 + (t - t1) / (t2 - t1) * P2;
      const Vector3d A3 = (t3 - t) / (t3 - t2) * P2 + (t - t2) / (t3 - t2) * P3;
      const Vector3d B1 = (t2 - t) / (t2 - t0) * A1 + (t - t0) / (t2 - t0) * A2;
      const Vector3d B2 = (t3 - t) / (t3 - t1) * A2 + (t - t1) / (t3 - t1) * A3;
      out.push_back((t2 - t) / (t2 - t1) * B1 + (t - t1) / (t2 - t1) * B2);
    }
  }
  out.push_back(p.back());
  return out;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

double min_jerk(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * x * (10 - 15 * x + 6 * x * x);
}

}  // namespace

Demonstrations generate_demonstrations(const KinestheticGenerator& g, unsigned seed,
                                       const std::vector<std::string>& names) {
  if (names.size() != 3) throw InvalidArgument("demonstration generator: three axis names are needed");
  if (g.paths.empty()) throw InvalidArgument("demonstration generator: no paths");
  if (!(g.rate > 0 && g.speed > 0 && g.ramp >= 0 && g.noise >= 0 && g.via_jitter.minCoeff() >= 0 &&
        g.tremble_duration > 0 && g.hold >= 0 && g.speed_variation >= 0 && g.speed_variation <= 0.7))
    throw InvalidArgument(
        "demonstration generator: rate, speed, tremble_duration > 0; ramp, noise, via_jitter, hold >= 0; "
        "speed_variation in [0, 0.7]");
  Demonstrations out;
  out.names = names;
  const double dt = 1.0 / g.rate;
  for (size_t d = 0; d < g.paths.size(); ++d) {
    const auto& via = g.paths[d];
    if (via.size() < 2) throw InvalidArgument(cat("demonstration generator: path ", d + 1, " needs at least 2 points"));
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 1000003u + d);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);

    const Vector3d target = via.back();
    std::vector<Vector3d> pts = via;
    for (size_t i = 1; i + 1 < pts.size(); ++i)
      pts[i] += g.via_jitter.cwiseProduct(Vector3d(normal(rng), normal(rng), normal(rng)));
    // The hand overshoots the target first, then re-aims back and forth with shrinking amplitude.
    const Vector3d approach = (target - pts[pts.size() - 2]).normalized();
    if (!g.tremble.empty()) pts.back() = target + g.tremble[0] * approach;
    const std::vector<Vector3d> path = smooth_path(pts);
    std::vector<double> arc(path.size(), 0.0);
    for (size_t i = 1; i < path.size(); ++i) arc[i] = arc[i - 1] + (path[i] - path[i - 1]).norm();
    const double length = arc.back();

    // Uneven speed: a smooth random modulation of the nominal speed, from rest to rest. The time law
    // s(tau) integrates a weight w(tau) >= 0 that vanishes at both ends.
    const double T = length / g.speed + g.ramp;
    if (!(T * g.rate < 1e7) || !(g.tremble_duration * g.rate < 1e7) || !(g.hold * g.rate < 1e7))
      throw InvalidArgument(cat("demonstration generator: path ", d + 1, " would take more than 1e7 samples (",
                                "its length / speed, the tremble or the hold at ", g.rate, " Hz)"));
    const int steps = std::max(2, static_cast<int>(std::ceil(T * g.rate)));
    double amp[3], phase[3];
    for (int k = 0; k < 3; ++k) {
      amp[k] = (0.5 + 0.5 * uniform(rng)) / (k + 1);
      phase[k] = 2 * M_PI * uniform(rng);
    }
    const double amp_sum = amp[0] + amp[1] + amp[2];
    const double r = std::min(0.45, g.ramp / T);
    std::vector<double> cum(static_cast<size_t>(steps) + 1, 0.0);
    for (int i = 1; i <= steps; ++i) {
      const double tau = (i - 0.5) / steps;
      double mod = 0;
      for (int k = 0; k < 3; ++k) mod += amp[k] * std::sin(2 * M_PI * (k + 1) * tau + phase[k]);
      const double w = (1 + g.speed_variation * mod / amp_sum) * smoothstep(tau / r) * smoothstep((1 - tau) / r);
      cum[static_cast<size_t>(i)] = cum[static_cast<size_t>(i) - 1] + w;
    }
    std::vector<Vector3d> samples;
    size_t j = 0;
    for (int i = 0; i <= steps; ++i) {
      const double s = length * cum[static_cast<size_t>(i)] / cum.back();
      while (j + 1 < arc.size() - 1 && arc[j + 1] < s) ++j;
      const double seg = arc[j + 1] - arc[j];
      const double u = seg > 0 ? (s - arc[j]) / seg : 0.0;
      samples.push_back(path[j] + u * (path[j + 1] - path[j]));
    }
    // Re-aims: min-jerk moves to target - a1 u, target + a2 u, ..., then the target itself.
    Vector3d from = samples.back();
    const int per = std::max(2, static_cast<int>(std::round(g.tremble_duration * g.rate)));
    for (size_t k = 1; k <= g.tremble.size(); ++k) {
      const Vector3d to =
          k < g.tremble.size() ? Vector3d(target + (k % 2 ? -1.0 : 1.0) * g.tremble[k] * approach) : target;
      for (int i = 1; i <= per; ++i) samples.push_back(from + min_jerk(static_cast<double>(i) / per) * (to - from));
      from = to;
    }
    const int hold = static_cast<int>(std::round(g.hold * g.rate));
    for (int i = 0; i < hold; ++i) samples.push_back(target);

    Demonstration demo;
    demo.id = static_cast<int>(d + 1);
    const auto n = static_cast<Eigen::Index>(samples.size());
    demo.t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) * dt);
    demo.x.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      Vector3d p = samples[static_cast<size_t>(i)];
      if (i + 1 < n) p += g.noise * Vector3d(normal(rng), normal(rng), normal(rng));  // the last sample: the target
      demo.x.row(i) = p.transpose();
    }
    out.demos.push_back(std::move(demo));
  }
  return out;
}

}  // namespace lspbd
