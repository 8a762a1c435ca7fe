#include "lspbd/io/demonstrations.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/statistics.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;

double Demonstrations::mean_sampling_period() const {
  double sum = 0;
  for (const auto& d : demos) sum += (d.t(d.samples() - 1) - d.t(0)) / static_cast<double>(d.samples() - 1);
  return demos.empty() ? 0.0 : sum / static_cast<double>(demos.size());
}

double Demonstrations::longest_duration() const {
  double longest = 0;
  for (const auto& d : demos) longest = std::max(longest, d.t(d.samples() - 1) - d.t(0));
  return longest;
}

Eigen::VectorXd Demonstrations::mean_final_position() const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(dim());
  for (const auto& d : demos) g += d.x.row(d.samples() - 1).transpose();
  return demos.empty() ? g : Eigen::VectorXd(g / static_cast<double>(demos.size()));
}

void Demonstrations::validate() const {
  if (demos.empty()) throw InvalidArgument("demonstrations: the set is empty");
  if (names.empty()) throw InvalidArgument("demonstrations: no position dimensions");
  const bool vel = demos.front().xdot.size() != 0, acc = demos.front().xddot.size() != 0;
  for (const auto& d : demos) {
    const Index n = d.samples();
    if (n < 3) throw InvalidArgument(cat("demonstrations: demo ", d.id, " has ", n, " samples; at least 3 are needed"));
    if (d.x.rows() != n || d.x.cols() != dim())
      throw InvalidArgument(cat("demonstrations: demo ", d.id, " positions are ", d.x.rows(), " x ", d.x.cols(),
                                ", expected ", n, " x ", dim()));
    if ((d.xdot.size() != 0) != vel || (d.xddot.size() != 0) != acc)
      throw InvalidArgument(cat("demonstrations: demo ", d.id, " differs from demo ", demos.front().id,
                                " in having recorded velocities or accelerations"));
    if (vel && (d.xdot.rows() != n || d.xdot.cols() != dim()))
      throw InvalidArgument(cat("demonstrations: demo ", d.id, " recorded velocities have the wrong size"));
    if (acc && (d.xddot.rows() != n || d.xddot.cols() != dim()))
      throw InvalidArgument(cat("demonstrations: demo ", d.id, " recorded accelerations have the wrong size"));
    if (!d.t.allFinite() || !d.x.allFinite() || !d.xdot.allFinite() || !d.xddot.allFinite())
      throw InvalidArgument(cat("demonstrations: demo ", d.id, " has a NaN or infinite value"));
    for (Index i = 1; i < n; ++i)
      if (!(d.t(i) > d.t(i - 1)))
        throw InvalidArgument(cat("demonstrations: demo ", d.id, " time is not increasing at sample ", i));
  }
}

Kinematics differentiate(const Demonstration& demo, int order, int stride) {
  if (order < 0 || order > 2) throw InvalidArgument(cat("differentiate: order must be 0, 1 or 2, got ", order));
  if (stride < 1) throw InvalidArgument(cat("differentiate: stride must be >= 1, got ", stride));
  const Index n = demo.samples(), d = demo.x.cols();
  if (n < order + 1)
    throw InvalidArgument(cat("differentiate: demo ", demo.id, " has ", n, " samples, too few for order ", order));
  // Full-rate derivatives first (backward differences, or the recorded ones), then the stride.
  Eigen::MatrixXd v, a;
  Index first = 0;
  if (order >= 1) {
    if (demo.xdot.size() != 0) {
      v = demo.xdot;
    } else {
      v.setZero(n, d);
      for (Index i = 1; i < n; ++i) v.row(i) = (demo.x.row(i) - demo.x.row(i - 1)) / (demo.t(i) - demo.t(i - 1));
      first = 1;
    }
  }
  if (order >= 2) {
    if (demo.xddot.size() != 0) {
      a = demo.xddot;
    } else {
      a.setZero(n, d);
      for (Index i = first + 1; i < n; ++i) a.row(i) = (v.row(i) - v.row(i - 1)) / (demo.t(i) - demo.t(i - 1));
      first += 1;
    }
  }
  const Index kept = (n - first + stride - 1) / stride;
  Kinematics k;
  k.t.resize(kept);
  k.x.resize(kept, d);
  if (order >= 1) k.xdot.resize(kept, d);
  if (order >= 2) k.xddot.resize(kept, d);
  for (Index j = 0; j < kept; ++j) {
    const Index i = first + j * stride;
    k.t(j) = demo.t(i);
    k.x.row(j) = demo.x.row(i);
    if (order >= 1) k.xdot.row(j) = v.row(i);
    if (order >= 2) k.xddot.row(j) = a.row(i);
  }
  return k;
}

Demonstration downsample(const Demonstration& d, int factor) {
  if (factor < 1) throw InvalidArgument(cat("downsample: factor must be >= 1, got ", factor));
  std::vector<Index> keep;
  for (Index i = 0; i < d.samples(); i += factor) keep.push_back(i);
  Demonstration s;
  s.id = d.id;
  s.t = d.t(keep);
  s.x = d.x(keep, Eigen::all);
  if (d.xdot.size()) s.xdot = d.xdot(keep, Eigen::all);
  if (d.xddot.size()) s.xddot = d.xddot(keep, Eigen::all);
  return s;
}

RecordedPace measure_pace(const Demonstrations& demos) {
  // Central differences over about kPaceSpan: a human motion's content is below a few Hz, while differences
  // over one 10 ms period turn 0.1 mm of residual noise into metres per second squared.
  constexpr double kPaceSpan = 0.05;  // s
  RecordedPace p;
  std::vector<double> accelerations, periods;
  for (const auto& d : demos.demos) {
    const Index n = d.samples();
    for (Index i = 1; i < n; ++i) periods.push_back(d.t(i) - d.t(i - 1));
  }
  p.sample_period = median(periods);
  const Index k = std::max<Index>(1, std::lround(0.5 * kPaceSpan / p.sample_period));
  for (const auto& d : demos.demos) {
    const Index n = d.samples();
    if (n < 2 * k + 1) continue;
    // v at the midpoints i = k .. n-1-k, then a between velocities k samples apart on each side.
    Eigen::MatrixXd v(n, d.x.cols());
    v.setZero();
    for (Index i = k; i + k < n; ++i) {
      v.row(i) = (d.x.row(i + k) - d.x.row(i - k)) / (d.t(i + k) - d.t(i - k));
      p.peak_speed = std::max(p.peak_speed, v.row(i).norm());
    }
    for (Index i = 2 * k; i + 2 * k < n; ++i)
      accelerations.push_back((v.row(i + k) - v.row(i - k)).norm() / (d.t(i + k) - d.t(i - k)));
  }
  p.acceleration_p99 = quantile(accelerations, 0.99);
  return p;
}

bool is_unit_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > 16) return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

Demonstrations downsample(const Demonstrations& demos, int factor) {
  if (factor < 1) throw InvalidArgument(cat("downsample: factor must be >= 1, got ", factor));
  Demonstrations out;
  out.names = demos.names;
  out.unit = demos.unit;
  out.recorded_pace = demos.recorded_pace;
  for (const auto& d : demos.demos) {
    Demonstration s = downsample(d, factor);
    s.xdot.resize(0, 0);  // differenced again at the new rate
    s.xddot.resize(0, 0);
    out.demos.push_back(std::move(s));
  }
  return out;
}

Demonstrations at_training_rate(const Demonstrations& recorded, double rate) {
  if (rate <= 0) return recorded;
  const double recorded_rate = 1.0 / recorded.mean_sampling_period();
  return downsample(recorded, std::max(1, static_cast<int>(std::lround(recorded_rate / rate))));
}

}  // namespace lspbd
