#include "lspbd/preprocess/repair.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/statistics.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::VectorXd;

namespace {

// Median of buf[0, size) (reordered); the upper middle one for an even count is enough for a threshold.
double median_in_place(std::vector<double>& buf) {
  if (buf.empty()) return 0.0;
  const auto mid = buf.begin() + static_cast<long>(buf.size() / 2);
  std::nth_element(buf.begin(), mid, buf.end());
  return *mid;
}

// The q-quantile by linear interpolation between order statistics (0 for none).
double quantile_of(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(pos);
  return lo + 1 < v.size() ? v[lo] + (pos - static_cast<double>(lo)) * (v[lo + 1] - v[lo]) : v[lo];
}

std::string number(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

std::string seconds(double v) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << v;
  return os.str();
}

// The recording's steps (step i goes from sample i-1 to sample i; entry 0 unused) and its own statistics.
struct Steps {
  VectorXd dt, len, speed;  // period, length |dx|, speed |dx| / max(dt, local period)
  VectorXd local_speed;     // median speed of the `window` steps on each side (the step itself left out)
  VectorXd gap_period;      // median period of the same steps: what a gap is measured against
  VectorXd local_period;    // mean period of the kPeriodSteps on each side, gaps left out: what periods are counted in
  double period = 0;        // median period
  double high_speed = 0;    // 95th percentile of the speeds over the moving part
  double noise_step = 0;    // the noise of one step's length, units
};

constexpr Index kPeriodSteps = 25;

Steps measure(const Demonstration& d, const RepairParams& p) {
  const Index n = d.samples(), dims = d.x.cols();
  Steps s;
  s.dt = VectorXd::Zero(n);
  s.len = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) {
    s.dt(i) = d.t(i) - d.t(i - 1);
    s.len(i) = (d.x.row(i) - d.x.row(i - 1)).norm();
  }
  s.period = median(std::vector<double>(s.dt.data() + 1, s.dt.data() + n));
  const Index w = std::max(1, p.window);
  std::vector<double> buf;
  s.gap_period = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) {
    buf.clear();
    for (Index j = std::max<Index>(1, i - w); j <= std::min(n - 1, i + w); ++j)
      if (j != i) buf.push_back(s.dt(j));
    s.gap_period(i) = buf.empty() ? s.period : median_in_place(buf);
  }
  // The mean, not the median, and over kPeriodSteps on each side: stamp jitter cancels in a sum of consecutive
  // periods (it telescopes), leaving 4 stamps' jitter over 2 kPeriodSteps periods; a rate that wanders over a few
  // seconds is still followed. Over a 15-sample gap that is 0.06 period, next to the up to 0.4 period of its own
  // two stamps' jitter: the count rounds right.
  s.local_period = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) {
    double sum = 0;
    int count = 0;
    for (Index j = std::max<Index>(1, i - kPeriodSteps); j <= std::min(n - 1, i + kPeriodSteps); ++j)
      if (j != i && s.dt(j) <= p.gap_factor * s.gap_period(j)) sum += s.dt(j), ++count;
    s.local_period(i) = count ? sum / count : s.gap_period(i);
  }
  // Divided by the local period when the step is shorter: stamp jitter never makes a step look fast. A real gap
  // (dt above the local period) divides by its own dt, so motion across it stays plausible.
  s.speed = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) s.speed(i) = s.len(i) / std::max(s.dt(i), s.local_period(i));
  s.local_speed = VectorXd::Zero(n);
  for (Index i = 1; i < n; ++i) {
    buf.clear();
    for (Index j = std::max<Index>(1, i - w); j <= std::min(n - 1, i + w); ++j)
      if (j != i) buf.push_back(s.speed(j));
    s.local_speed(i) = median_in_place(buf);
  }
  // The moving part: between the first sample moving_share of the extent away from the start and the last one
  // as far from the end, so that the rests at the ends do not pull the high speed down.
  double extent = 0;
  for (Index i = 1; i < n; ++i) extent = std::max(extent, (d.x.row(i) - d.x.row(0)).norm());
  const double away = p.moving_share * extent;
  Index first = 0, last = n - 1;
  while (first < n - 1 && (d.x.row(first) - d.x.row(0)).norm() <= away) ++first;
  while (last > 0 && (d.x.row(last) - d.x.row(n - 1)).norm() <= away) --last;
  std::vector<double> moving;
  for (Index i = std::max<Index>(1, first); i <= last; ++i) moving.push_back(s.speed(i));
  if (moving.size() < 5) moving.assign(s.speed.data() + 1, s.speed.data() + n);
  s.high_speed = quantile_of(std::move(moving), 0.95);
  // Noise from second differences (motion at 100 Hz hardly shows in them; the median ignores the defects):
  // per axis sd = 1.4826 MAD / sqrt(6); one step's length has sd about sqrt(2 d) times that.
  std::vector<double> second;
  for (Index i = 1; i + 1 < n; ++i)
    for (Index j = 0; j < dims; ++j) second.push_back(std::abs(d.x(i + 1, j) - 2 * d.x(i, j) + d.x(i - 1, j)));
  const double sd = 1.4826 * median(std::move(second)) / std::sqrt(6.0);
  s.noise_step = sd * std::sqrt(2.0 * static_cast<double>(dims));
  return s;
}

// A polynomial in t fitted by least squares to the samples on both sides of a repaired interval, the right
// side's times shifted by `shift` (a skip's lost time): what the interval is filled from, and, for a skip, what
// tells its lost time (the shift that fits best). Fitting both sides at once uses the positions, speeds and
// curvature around the interval together, and averages the tremor and noise that a derivative at one end would
// take in (a hand's 0.5 mm at 9 Hz is 28 mm/s of velocity, 8% of a 0.35 m/s reach: over a 15-sample skip, more
// than a period of lost time).
struct Bridge {
  double origin = 0, scale = 1;  // tau = (t - origin) / scale
  MatrixXd c;                    // (degree + 1) x dims
  double rss = 0;                // residual sum of squares
  bool ok = false;

  [[nodiscard]] RowVectorXd at(double t) const {
    const double tau = (t - origin) / scale;
    RowVectorXd v = RowVectorXd::Zero(c.cols());
    for (Index k = c.rows() - 1; k >= 0; --k) v = v * tau + c.row(k);
    return v;
  }
  [[nodiscard]] RowVectorXd slope(double t) const {
    const double tau = (t - origin) / scale;
    RowVectorXd v = RowVectorXd::Zero(c.cols());
    for (Index k = c.rows() - 1; k >= 1; --k) v = v * tau + static_cast<double>(k) * c.row(k);
    return v / scale;
  }
};

// Degree 5 over fit_window (0.35 s) on each side: the best quintic misses a minimum-jerk reach (a quintic in time)
// only where its submovements overlap, by hundredths of a millimetre; a shorter window or a lower degree follows
// the tremor (docs/design.md has the measurements). Fewer samples lower the degree.
constexpr int kBridgeDegree = 5;

Bridge fit_bridge(const VectorXd& t, const MatrixXd& x, const std::vector<Index>& left, const std::vector<Index>& right,
                  double shift) {
  Bridge b;
  const Index total = static_cast<Index>(left.size() + right.size());
  const int degree = static_cast<int>(std::min<Index>(kBridgeDegree, total - 2));
  if (left.empty() || right.empty() || degree < 1) return b;
  const double lo = t(left.back()), hi = t(right.back()) + shift;
  b.origin = 0.5 * (t(left.front()) + t(right.front()) + shift);
  b.scale = std::max(0.5 * (hi - lo), 1e-300);
  MatrixXd V(total, degree + 1), X(total, x.cols());
  Index r = 0;
  for (const auto* part : {&left, &right})
    for (Index k : *part) {
      const double tau = (t(k) + (part == &right ? shift : 0.0) - b.origin) / b.scale;
      double power = 1;
      for (int c = 0; c <= degree; ++c, power *= tau) V(r, c) = power;
      X.row(r++) = x.row(k);
    }
  b.c = V.colPivHouseholderQr().solve(X);
  b.rss = (V * b.c - X).squaredNorm();
  b.ok = b.c.allFinite();
  return b;
}

// The least-squares slope of x over t on the samples `idx` (zero for fewer than two).
RowVectorXd line_slope(const VectorXd& t, const MatrixXd& x, const std::vector<Index>& idx) {
  RowVectorXd v = RowVectorXd::Zero(x.cols());
  if (idx.size() < 2) return v;
  double mt = 0;
  RowVectorXd mx = RowVectorXd::Zero(x.cols());
  for (Index k : idx) mt += t(k), mx += x.row(k);
  mt /= static_cast<double>(idx.size()), mx /= static_cast<double>(idx.size());
  double stt = 0;
  for (Index k : idx) stt += (t(k) - mt) * (t(k) - mt), v += (t(k) - mt) * (x.row(k) - mx);
  return v / stt;
}

// Up to `count` kept samples from `from` in direction `dir` (+1, -1), within `span` s of it: past dropped samples
// and the repairs whose time is known, but not across a `stop` (stop[k]: a skip whose lost time is not known yet
// lies just before sample k).
std::vector<Index> side(const VectorXd& t, const std::vector<char>& drop, const std::vector<char>& stop, Index from,
                        int dir, int count, double span) {
  std::vector<Index> out{from};
  const Index n = static_cast<Index>(drop.size());
  for (Index k = from, next = from + dir; static_cast<int>(out.size()) < count && next >= 0 && next < n;
       k = next, next += dir) {
    if (stop[static_cast<size_t>(dir > 0 ? next : k)] || std::abs(t(next) - t(from)) > span) break;
    if (!drop[static_cast<size_t>(next)]) out.push_back(next);
  }
  return out;
}

// The distance from q to the segment a-b.
double distance_to_segment(const RowVectorXd& q, const RowVectorXd& a, const RowVectorXd& b) {
  const RowVectorXd ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (q - a - s * ab).norm();
}

}  // namespace

const char* defect_name(DefectKind kind) noexcept {
  switch (kind) {
    case DefectKind::gap:
      return "gap";
    case DefectKind::skip:
      return "skip";
    case DefectKind::hold:
      return "hold";
    case DefectKind::spike:
      return "spike";
  }
  return "?";
}

std::string describe(const Defect& d) {
  std::string what;
  switch (d.kind) {
    case DefectKind::gap:
      what = cat(seconds(d.lost_time), " s without samples, about ", d.samples, " missing; ", number(d.size),
                 " units moved across it");
      break;
    case DefectKind::skip:
      what = cat(number(d.size), " units in one sample");
      break;
    case DefectKind::hold:
      what = cat(d.samples, " samples frozen, then ", number(d.size), " units in one sample");
      break;
    case DefectKind::spike:
      what = cat(d.samples, d.samples == 1 ? " sample " : " samples ", number(d.size), " units off");
      break;
  }
  return cat(defect_name(d.kind), " at t = ", seconds(d.time), " s (", what, "): ", d.action);
}

Demonstration repair_recording(const Demonstration& demo, const RepairParams& p, RepairReport* report) {
  const Index n = demo.samples(), dims = demo.x.cols();
  if (n < 3 || demo.x.rows() != n)
    throw InvalidArgument(cat("recording repair: demo ", demo.id, " has ", n, " stamps and ", demo.x.rows(),
                              " positions; at least 3 of each, as many of each, are needed"));
  for (Index i = 1; i < n; ++i)
    if (!(demo.t(i) > demo.t(i - 1)))
      throw InvalidArgument(cat("recording repair: demo ", demo.id, " time is not increasing at sample ", i));
  if (!(p.speed_factor > 0 && p.local_factor > 0 && p.noise_factor >= 0 && p.gap_factor > 1 && p.window >= 1 &&
        p.max_spike >= 1 && p.max_hold >= 1 && p.still_share > 0 && p.still_share < 1 && p.fit_window > 0 &&
        p.max_fill_share > 0 && p.moving_share >= 0 && p.moving_share < 0.5 && p.uniform_tolerance >= 0))
    throw InvalidArgument(
        "recording repair: factors must be > 0 (gap factor > 1), the still share in (0, 1), the moving share in "
        "[0, 0.5), windows and sample counts >= 1");

  const Steps s = measure(demo, p);
  const int fit_samples = static_cast<int>(std::clamp(std::lround(p.fit_window / s.period), 3L, 1000L));
  RepairReport rep;
  rep.demo = demo.id;
  rep.period = s.period;
  rep.high_speed = s.high_speed;
  rep.samples_in = n;
  {
    std::vector<double> dev;
    for (Index i = 1; i < n; ++i) dev.push_back(std::abs(s.dt(i) - s.period));
    rep.jitter = 1.4826 * median(std::move(dev));
  }

  // 1. Find the defects, left to right, on the recording as given.
  std::vector<char> drop(static_cast<size_t>(n), 0), brk(static_cast<size_t>(n), 0);
  auto gap = [&](Index i) { return s.dt(i) > p.gap_factor * s.gap_period(i); };
  auto fast = [&](double speed, Index i) {
    return speed > p.speed_factor * s.high_speed && speed > p.local_factor * s.local_speed(i);
  };
  auto implausible = [&](Index i) {
    return !gap(i) && fast(s.speed(i), i) && s.len(i) > p.noise_factor * s.noise_step;
  };
  // Frozen samples before the jump into sample i: the longest run of steps each shorter than still_share of the
  // median step of the `window` steps before the run (a hand that stops decelerates over many samples; a frozen
  // sensor stops in one).
  auto frozen_before = [&](Index i) {
    int run = 0;
    double longest = 0;
    for (int c = 1; c <= p.max_hold; ++c) {
      const Index first = i - c;  // the run's first step
      if (first - 3 < 1 || drop[static_cast<size_t>(first)] || brk[static_cast<size_t>(first)]) break;
      longest = std::max(longest, s.len(first));
      std::vector<double> before;
      for (Index j = std::max<Index>(1, first - p.window); j < first; ++j) before.push_back(s.len(j));
      const double typical = median(std::move(before));
      if (!(longest <= p.still_share * typical)) break;
      run = c;
    }
    return run;
  };
  bool searched = n >= p.min_samples && s.high_speed > 0;
  std::vector<size_t> skips;
  for (Index i = 1; searched && i < n; ++i) {
    Defect f;
    f.index = i;
    f.time = demo.t(i);
    f.size = s.len(i);
    if (gap(i)) {
      const long periods = std::max(2L, std::lround(s.dt(i) / s.local_period(i)));
      f.kind = DefectKind::gap;
      f.samples = static_cast<int>(periods - 1);
      f.lost_time = s.dt(i) - s.local_period(i);
      f.action = "interpolated";
      brk[static_cast<size_t>(i)] = 1;
      rep.defects.push_back(f);
      continue;
    }
    if (!implausible(i)) continue;
    // A spike: an implausible step back within max_spike samples, opposite to the first and about as long, after
    // which the motion from before the excursion continues at a plausible speed.
    Index back = -1;
    const RowVectorXd out_step = demo.x.row(i) - demo.x.row(i - 1);
    for (Index j = i + 1; j < n && j <= i + p.max_spike; ++j) {
      if (gap(j)) break;
      const RowVectorXd back_step = demo.x.row(j) - demo.x.row(j - 1);
      if (!implausible(j) || back_step.dot(out_step) >= 0) continue;
      // Back by about as much as it went out (give or take the motion meanwhile): not a skip or hold's jump paired
      // with the return of a spike after it.
      const double moved = 2 * s.local_speed(i) * s.local_period(i);
      if ((out_step + back_step).norm() > 0.5 * std::min(out_step.norm(), back_step.norm()) + moved) continue;
      const double span = std::max(demo.t(j) - demo.t(i - 1), static_cast<double>(j - i + 1) * s.local_period(i));
      if (!fast((demo.x.row(j) - demo.x.row(i - 1)).norm() / span, i)) {
        back = j;
        break;
      }
    }
    if (back > 0) {
      f.kind = DefectKind::spike;
      f.samples = static_cast<int>(back - i);
      f.size = 0;
      for (Index k = i; k < back; ++k) {
        f.size = std::max(f.size, distance_to_segment(demo.x.row(k), demo.x.row(i - 1), demo.x.row(back)));
        drop[static_cast<size_t>(k)] = 1;
      }
      f.action = "dropped, interpolated";
      brk[static_cast<size_t>(back)] = 1;
      rep.defects.push_back(f);
      i = back;
      continue;
    }
    if (const int run = frozen_before(i); run > 0) {
      f.kind = DefectKind::hold;
      f.samples = run;
      f.index = i - run;  // the first frozen sample
      f.time = demo.t(f.index);
      for (Index k = i - run; k < i; ++k) drop[static_cast<size_t>(k)] = 1;
      f.action = "dropped, interpolated";
      brk[static_cast<size_t>(i)] = 1;
      rep.defects.push_back(f);
      continue;
    }
    f.kind = DefectKind::skip;
    brk[static_cast<size_t>(i)] = 1;
    skips.push_back(rep.defects.size());
    rep.defects.push_back(f);
  }

  // 2. The time each skip lost, in whole local periods: the shift of the samples after it that the bridge through
  // both sides fits best. The motion's speed along the jump bounds the search (and a jump against the motion
  // cannot be a skip).
  VectorXd shift = VectorXd::Zero(n);
  std::vector<char> pending(static_cast<size_t>(n), 0);  // the skips not estimated yet
  for (size_t k : skips) pending[static_cast<size_t>(rep.defects[k].index)] = 1;
  for (size_t k : skips) {
    Defect& f = rep.defects[k];
    const Index b = f.index, a = b - 1;  // a skip's neighbours are both kept
    const VectorXd t_now = demo.t + shift;
    pending[static_cast<size_t>(b)] = 0;
    const std::vector<Index> left = side(t_now, drop, pending, a, -1, fit_samples, 2 * p.fit_window),
                             right = side(t_now, drop, pending, b, +1, fit_samples, 2 * p.fit_window);
    const RowVectorXd chord = demo.x.row(b) - demo.x.row(a);
    const double length = chord.norm();
    const double along = 0.5 * (line_slope(t_now, demo.x, left) + line_slope(t_now, demo.x, right)).dot(chord) / length;
    if (!(along > 0))
      throw InvalidArgument(cat("recording repair: demo ", demo.id, ": a jump of ", number(length),
                                " units at t = ", seconds(demo.t(b)),
                                " s that the motion around it does not explain (neither a time gap, lost samples, "
                                "a frozen sensor nor a spike); leave the demo out or switch the repair off"));
    const double period = s.local_period(b), guess = length / along;
    const long most = std::max(3L, std::min(std::lround(2.5 * guess / period) + 2, static_cast<long>(n)));
    long periods = 0;
    double best = std::numeric_limits<double>::infinity();
    for (long m = 2; m <= most; ++m) {
      const Bridge fit = fit_bridge(t_now, demo.x, left, right, static_cast<double>(m) * period - s.dt(b));
      if (fit.ok && fit.rss < best) best = fit.rss, periods = m;
    }
    if (!periods) periods = std::max(2L, std::lround(guess / period));  // too few samples around it to fit
    f.samples = static_cast<int>(periods - 1);
    f.lost_time = static_cast<double>(periods) * period - s.dt(b);
    f.action = cat(f.samples, " samples' time restored (", seconds(f.lost_time), " s), interpolated");
    shift.tail(n - b).array() += f.lost_time;
  }
  const VectorXd t = demo.t + shift;  // the real time axis

  // 3. Refuse what interpolation would invent: a repaired interval over max_fill_share of the duration.
  const double duration = t(n - 1) - t(0);
  for (const Defect& f : rep.defects) {
    Index a = f.index - 1, b = f.index;
    while (a > 0 && drop[static_cast<size_t>(a)]) --a;
    while (b < n - 1 && drop[static_cast<size_t>(b)]) ++b;
    const double span = t(b) - t(a);
    if (span > p.max_fill_share * duration)
      throw InvalidArgument(cat("recording repair: demo ", demo.id, ": the ", defect_name(f.kind),
                                " at t = ", seconds(f.time), " s leaves ", seconds(span),
                                " s to interpolate, more than ", number(100 * p.max_fill_share), "% of the demo's ",
                                seconds(duration), " s; split the recording there or leave the demo out"));
  }

  const bool uniform = (s.dt.tail(n - 1).array() - s.period).abs().maxCoeff() <= p.uniform_tolerance * s.period;
  if (rep.defects.empty() && (uniform || !p.resample)) {
    rep.samples_out = n;
    if (report) *report = std::move(rep);
    return demo;
  }

  // 4. Interpolate the kept samples on the real axis: cubic Hermite between neighbours (velocities from the
  // parabola through three samples), and across each repaired interval the bridge fitted to both sides, moved
  // linearly so that it meets the samples at its ends.
  std::vector<Index> kept;
  for (Index i = 0; i < n; ++i)
    if (!drop[static_cast<size_t>(i)]) kept.push_back(i);
  const Index m = static_cast<Index>(kept.size());
  std::vector<char> joined(static_cast<size_t>(m), 0);  // joined[k]: no defect between kept[k - 1] and kept[k]
  for (Index k = 1; k < m; ++k)
    joined[static_cast<size_t>(k)] = kept[k] == kept[k - 1] + 1 && !brk[static_cast<size_t>(kept[k])];
  struct Fill {
    Bridge bridge;
    RowVectorXd start, end;  // the bridge's misses at the interval's two samples
  };
  std::vector<Fill> fills(static_cast<size_t>(m));  // fills[k]: across kept[k - 1] .. kept[k] when not joined
  MatrixXd slope = MatrixXd::Zero(m, dims);
  std::vector<char> has_slope(static_cast<size_t>(m), 0);
  for (Index k = 1; k < m; ++k) {
    if (joined[static_cast<size_t>(k)]) continue;
    const Index a = kept[k - 1], b = kept[k];
    Fill& f = fills[static_cast<size_t>(k)];
    f.bridge = fit_bridge(t, demo.x, side(t, drop, pending, a, -1, fit_samples, 2 * p.fit_window),
                          side(t, drop, pending, b, +1, fit_samples, 2 * p.fit_window), 0.0);
    if (!f.bridge.ok) continue;  // Hermite with the neighbours' chords, below
    f.start = demo.x.row(a) - f.bridge.at(t(a));
    f.end = demo.x.row(b) - f.bridge.at(t(b));
    const RowVectorXd tilt = (f.end - f.start) / (t(b) - t(a));
    slope.row(k - 1) = f.bridge.slope(t(a)) + tilt, has_slope[static_cast<size_t>(k - 1)] = 1;
    slope.row(k) = f.bridge.slope(t(b)) + tilt, has_slope[static_cast<size_t>(k)] = 1;
  }
  for (Index k = 0; k < m; ++k) {
    if (has_slope[static_cast<size_t>(k)]) continue;
    const Index lo = kept[std::max<Index>(k - 1, 0)], hi = kept[std::min(k + 1, m - 1)], i = kept[k];
    if (lo < i && i < hi) {  // the derivative of the parabola through the three samples
      const double h0 = t(i) - t(lo), h1 = t(hi) - t(i);
      const RowVectorXd s0 = (demo.x.row(i) - demo.x.row(lo)) / h0, s1 = (demo.x.row(hi) - demo.x.row(i)) / h1;
      slope.row(k) = (h1 * s0 + h0 * s1) / (h0 + h1);
    } else if (lo < hi) {  // an end: the chord to its neighbour
      slope.row(k) = (demo.x.row(hi) - demo.x.row(lo)) / (t(hi) - t(lo));
    }
  }
  std::vector<double> times;
  if (p.resample) {
    const long intervals = std::max(1L, std::lround(duration / s.period));
    for (long k = 0; k < intervals; ++k) times.push_back(t(0) + duration * static_cast<double>(k) / intervals);
    times.push_back(t(n - 1));
  } else {  // the kept stamps, the dropped ones, and the missing periods of gaps and skips
    for (Index i = 0; i < n; ++i) times.push_back(t(i));
    for (const Defect& f : rep.defects)
      if (f.kind == DefectKind::gap || f.kind == DefectKind::skip)
        for (int k = 1; k <= f.samples; ++k)
          times.push_back(t(f.index - 1) + (t(f.index) - t(f.index - 1)) * k / (f.samples + 1));
    std::sort(times.begin(), times.end());
  }
  const Index out_n = static_cast<Index>(times.size());
  Demonstration out;
  out.id = demo.id;
  out.t = Eigen::Map<const VectorXd>(times.data(), out_n);
  out.x.resize(out_n, dims);
  const bool vel = demo.xdot.size() != 0, acc = demo.xddot.size() != 0;
  if (vel) out.xdot.resize(out_n, dims);
  if (acc) out.xddot.resize(out_n, dims);
  Index k = 0;
  for (Index r = 0; r < out_n; ++r) {
    const double g = out.t(r);
    while (k + 2 < m && t(kept[k + 1]) <= g) ++k;
    const Index i0 = kept[k], i1 = kept[std::min(k + 1, m - 1)];
    const double h = t(i1) - t(i0);
    const double u = h > 0 ? std::clamp((g - t(i0)) / h, 0.0, 1.0) : 0.0;
    const Fill& f = fills[static_cast<size_t>(std::min(k + 1, m - 1))];
    if (k + 1 < m && !joined[static_cast<size_t>(k + 1)] && f.bridge.ok && u > 0 && u < 1) {
      out.x.row(r) = f.bridge.at(g) + (1 - u) * f.start + u * f.end;
    } else {
      const double u2 = u * u, u3 = u2 * u;
      out.x.row(r) = (2 * u3 - 3 * u2 + 1) * demo.x.row(i0) + (u3 - 2 * u2 + u) * h * slope.row(k) +
                     (-2 * u3 + 3 * u2) * demo.x.row(i1) + (u3 - u2) * h * slope.row(std::min(k + 1, m - 1));
    }
    if (vel) out.xdot.row(r) = (1 - u) * demo.xdot.row(i0) + u * demo.xdot.row(i1);
    if (acc) out.xddot.row(r) = (1 - u) * demo.xddot.row(i0) + u * demo.xddot.row(i1);
  }
  rep.resampled = p.resample;
  if (p.resample) rep.period = duration / static_cast<double>(out_n - 1);
  rep.samples_out = out_n;
  if (report) *report = std::move(rep);
  return out;
}

}  // namespace lspbd
