#include "lspbd/preprocess/preprocess.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

std::string significant(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

int round_down_odd(int n) { return n % 2 ? n : n - 1; }

Demonstration rows(const Demonstration& d, Index first, Index count) {
  Demonstration out;
  out.id = d.id;
  out.t = d.t.segment(first, count);
  out.x = d.x.middleRows(first, count);
  if (d.xdot.size()) out.xdot = d.xdot.middleRows(first, count);
  if (d.xddot.size()) out.xddot = d.xddot.middleRows(first, count);
  return out;
}

}  // namespace

int smoothing_window(const Demonstration& demo, int order) {
  const Index n = demo.samples();
  const double period = n > 1 ? (demo.t(n - 1) - demo.t(0)) / static_cast<double>(n - 1) : 1.0;
  int w = static_cast<int>(std::lround(0.15 / period));
  w = std::max({w, order + 2, 5});
  if (w % 2 == 0) ++w;
  return std::min(w, round_down_odd(static_cast<int>(n / 5)));
}

Demonstration smooth_positions(const Demonstration& demo, const SmoothingParams& p) {
  if (p.order < 1) throw InvalidArgument(cat("smoothing: the polynomial order must be >= 1, got ", p.order));
  const Index n = demo.samples();
  const bool automatic = p.window <= 0;
  const int w = automatic ? smoothing_window(demo, p.order) : p.window;
  if (!automatic && (w % 2 == 0 || w <= p.order))
    throw InvalidArgument(cat("smoothing: the window must be an odd number of samples > the order (", p.order,
                              "), got ", w));
  Demonstration out;
  out.id = demo.id;
  out.t = demo.t;
  out.x = demo.x;
  if (w > n || w <= p.order + 1) return out;  // too short a demo to smooth (or a window that fits exactly)
  const Index h = w / 2;
  MatrixXd V(w, p.order + 1);
  for (Index i = 0; i < n; ++i) {
    const Index lo = std::clamp<Index>(i - h, 0, n - w);
    // Local polynomial in the time from sample i, scaled to the window's span for conditioning.
    const double scale = std::max(demo.t(lo + w - 1) - demo.t(lo), 1e-300);
    for (Index r = 0; r < w; ++r) {
      const double tau = (demo.t(lo + r) - demo.t(i)) / scale;
      double power = 1;
      for (Index c = 0; c <= p.order; ++c, power *= tau) V(r, c) = power;
    }
    const MatrixXd coeff = V.colPivHouseholderQr().solve(demo.x.middleRows(lo, w));
    out.x.row(i) = coeff.row(0);  // the polynomial at tau = 0
  }
  return out;
}

std::pair<Index, Index> moving_range(const Demonstration& demo, const TrimParams& p) {
  if (!(p.rest_share >= 0 && p.rest_share < 0.5))
    throw InvalidArgument(cat("trimming: the rest share must be in [0, 0.5), got ", p.rest_share));
  const Index n = demo.samples();
  double extent = 0;
  for (Index i = 1; i < n; ++i) extent = std::max(extent, (demo.x.row(i) - demo.x.row(0)).norm());
  // Displacement, not speed: sensor noise makes a resting hand's differenced speed jitter, its position hardly.
  const double rest = p.rest_share * extent;
  Index first = 0, last = n - 1;
  while (first + 1 < n && (demo.x.row(first + 1) - demo.x.row(0)).norm() <= rest) ++first;
  while (last > first && (demo.x.row(last - 1) - demo.x.row(n - 1)).norm() <= rest) --last;
  if (last - first + 1 < 3) return {0, n - 1};  // keep 3 samples at least, to difference to the second order
  return {first, last};
}

Demonstration trim_rest(const Demonstration& demo, const TrimParams& p) {
  const auto [first, last] = moving_range(demo, p);
  return rows(demo, first, last - first + 1);
}

Demonstration align_end(const Demonstration& demo, const Eigen::Ref<const VectorXd>& goal) {
  if (goal.size() != demo.x.cols())
    throw InvalidArgument(cat("goal alignment: the goal has ", goal.size(), " entries for ", demo.x.cols(), " dimensions"));
  const Index n = demo.samples();
  VectorXd s = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) s(i) = s(i - 1) + (demo.x.row(i) - demo.x.row(i - 1)).norm();
  // A demo that does not move gets a shift proportional to time instead.
  if (s(n - 1) > 0)
    s /= s(n - 1);
  else
    s = (demo.t.array() - demo.t(0)) / (demo.t(n - 1) - demo.t(0));
  Demonstration out = demo;
  const Eigen::RowVectorXd offset = goal.transpose() - demo.x.row(n - 1);
  out.x += s * offset;
  out.x.row(n - 1) = goal.transpose();  // exactly, whatever the rounding
  out.xdot.resize(0, 0);                // recorded derivatives no longer match the shifted positions
  out.xddot.resize(0, 0);
  return out;
}

double suggest_training_rate(const Demonstrations& demos, int samples_per_demo) {
  demos.validate();
  if (samples_per_demo < 2) throw InvalidArgument(cat("training rate rule: samples per demo must be >= 2, got ", samples_per_demo));
  std::vector<double> durations;
  for (const auto& d : demos.demos) durations.push_back(d.t(d.samples() - 1) - d.t(0));
  std::nth_element(durations.begin(), durations.begin() + static_cast<long>(durations.size() / 2), durations.end());
  const double duration = durations[durations.size() / 2];
  const double recorded = 1.0 / demos.mean_sampling_period();
  const double rate = std::max(1.0, std::round(samples_per_demo / duration));
  return std::min(rate, recorded);
}

std::vector<std::string> PreprocessReport::lines(const std::vector<std::string>& names) const {
  std::vector<std::string> out;
  size_t defects = 0, demos_with = 0, resampled = 0;
  int kinds[4] = {0, 0, 0, 0};
  double jitter = 0, period = 0;
  for (const auto& r : repairs) {
    if (r.resampled) ++resampled, jitter = std::max(jitter, r.jitter), period = std::max(period, r.period);
    if (r.defects.empty()) continue;
    std::string line = cat("demo ", r.demo, ": ");
    for (size_t k = 0; k < r.defects.size(); ++k) {
      line += (k ? "; " : "") + describe(r.defects[k]);
      ++kinds[static_cast<int>(r.defects[k].kind)];
    }
    out.push_back(line);
    defects += r.defects.size(), ++demos_with;
  }
  if (defects || resampled) {
    std::string line = "repaired recordings: ";
    if (defects) {
      line += cat(defects, defects == 1 ? " defect" : " defects", " in ", demos_with, " of ", repairs.size(),
                  " demos (");
      bool first = true;
      for (int k = 0; k < 4; ++k)
        if (kinds[k]) {
          const char* name = defect_name(static_cast<DefectKind>(k));
          line += cat(first ? "" : ", ", kinds[k], " ", name, kinds[k] > 1 ? "s" : "");
          first = false;
        }
      line += ")";
    } else {
      line += cat("no dropouts or outliers in ", repairs.size(), " demos");
    }
    if (resampled)
      line += cat("; ", resampled, " of ", repairs.size(), " resampled onto uniform grids at their median periods (",
                  significant(1000 * period), " ms; stamp jitter up to ", significant(1000 * jitter), " ms)");
    out.push_back(line);
  }
  if (window > 0) out.push_back(cat("smoothed positions: Savitzky-Golay, window ", window, " samples"));
  if (!trimmed_start.empty()) {
    int a = 0, b = 0;
    for (size_t k = 0; k < trimmed_start.size(); ++k) a += trimmed_start[k], b += trimmed_end[k];
    out.push_back(cat("trimmed rest: ", a, " samples at the starts, ", b, " at the ends (", trimmed_start.size(),
                      " demos)"));
  }
  if (goal.size()) {
    double worst = 0;
    for (double d : end_offset) worst = std::max(worst, d);
    std::ostringstream g;
    for (Index j = 0; j < goal.size(); ++j)
      g << (j ? ", " : "") << (static_cast<size_t>(j) < names.size() ? names[static_cast<size_t>(j)] : "?") << " "
        << goal(j);
    out.push_back(cat("aligned the ends to the goal (", g.str(), "); the farthest end was ", worst, " away"));
  }
  return out;
}

Demonstrations preprocess(const Demonstrations& demos, const PreprocessOptions& o, PreprocessReport* report) {
  demos.validate();
  PreprocessReport rep;
  Demonstrations out = demos;
  // Repair first: smoothing would smear a dropout's jump over its window, and differencing needs the real time axis.
  if (o.repair) {
    for (auto& d : out.demos) {
      RepairReport r;
      d = repair_recording(d, o.repairing, &r);
      rep.repairs.push_back(std::move(r));
    }
  }
  if (o.smooth) {
    for (auto& d : out.demos) d = smooth_positions(d, o.smoothing);
    rep.window = o.smoothing.window > 0 ? o.smoothing.window : smoothing_window(out.demos[0], o.smoothing.order);
  }
  // The goal is where the demonstrators came to rest: their smoothed last positions, taken before trimming.
  std::vector<std::pair<Index, Index>> ranges;
  for (const auto& d : out.demos)
    ranges.push_back(o.trim ? moving_range(d, o.trimming) : std::pair<Index, Index>{0, d.samples() - 1});
  const VectorXd goal = o.goal ? *o.goal : out.mean_final_position();
  if (goal.size() != demos.dim())
    throw InvalidArgument(cat("goal has ", goal.size(), " entries, the demonstrations have ", demos.dim(), " dimensions"));
  if (!goal.allFinite()) throw InvalidArgument("goal has a NaN or infinite entry");
  if (o.trim) {
    for (size_t k = 0; k < out.demos.size(); ++k) {
      Demonstration& d = out.demos[k];
      const auto [first, last] = ranges[k];
      rep.trimmed_start.push_back(static_cast<int>(first));
      rep.trimmed_end.push_back(static_cast<int>(d.samples() - 1 - last));
      d = rows(d, first, last - first + 1);
    }
  }
  if (o.align_goal) {
    for (auto& d : out.demos) {
      rep.end_offset.push_back((d.x.row(d.samples() - 1).transpose() - goal).norm());
      d = align_end(d, goal);
    }
    rep.goal = goal;
  }
  out.validate();
  if (report) *report = std::move(rep);
  return out;
}

}  // namespace lspbd
