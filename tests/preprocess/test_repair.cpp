// Recording repair against recordings whose truth is known by construction: a human reach (two overlapping
// minimum-jerk submovements through a via point, the hand's 8-10 Hz tremor on top, rest at both ends) sampled at
// 100 Hz with sensor noise and timestamp jitter, in millimetres or metres, and one dropout of each kind injected
// where the hand moves fast (where a dropout is 25-150 mm, as on the real arm). The expectation is the clean signal
// itself (closed form in time), never the repair's own output.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <regex>

#include "lspbd/core/error.hpp"
#include "lspbd/preprocess/preprocess.hpp"
#include "lspbd/preprocess/repair.hpp"
#include "support/case_count.hpp"

using namespace lspbd;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// The hand's path in closed form: a reach from a through (near) a via point to b, in two submovements that
// overlap (a human's speed profile with two bumps), and tremor of `tremor` per axis at 8-10 Hz.
struct Hand {
  Vector3d a, via, b, freq, phase;
  double t0 = 0, d1 = 1, d2 = 1, t1 = 0, tremor = 0.5, scale = 1, end = 0;

  [[nodiscard]] Vector3d at(double t) const {
    Vector3d x = a + (via - a) * min_jerk((t - t0) / d1) + (b - via) * min_jerk((t - t1) / d2);
    for (int j = 0; j < 3; ++j) x(j) += tremor * std::sin(2 * M_PI * freq(j) * t + phase(j));
    return scale * x;
  }
};

enum class Clock { exact, stamp_jitter, sampling_jitter, drifting };

// A recording of the hand and, per recorded sample, the true time its position was taken at.
struct Recording {
  Hand hand;
  Demonstration demo;
  VectorXd truth_time;
  double noise = 0;  // sensor noise sd, recording units

  [[nodiscard]] Vector3d truth(double t) const { return hand.at(t); }
  // Highest speed of the clean path, units/s (numerically, on a fine grid).
  [[nodiscard]] double peak_speed() const {
    double v = 0;
    for (double t = 0; t < hand.end; t += 0.001) v = std::max(v, (hand.at(t + 0.001) - hand.at(t)).norm() / 0.001);
    return v;
  }
};

// A reach of 300-500 mm in 1.4-2.2 s (peak speed 0.3-0.6 m/s), rests of 0.5-1 s, 100 Hz; sensor noise 0.15 mm.
// `slower` stretches the reach in time (5: a 0.06-0.12 m/s reach).
Recording record(unsigned seed, double scale, Clock clock, double tremor = 0.5, double noise = 0.15,
                 double slower = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> n01(0, 1);
  Recording r;
  Hand& h = r.hand;
  h.a = Vector3d(400 + 50 * u(rng), -200 + 50 * u(rng), 300 + 30 * u(rng));
  const Vector3d direction = Vector3d(-0.6 - 0.2 * u(rng), 0.6 + 0.2 * u(rng), -0.3 * u(rng)).normalized();
  h.b = h.a + (300 + 200 * u(rng)) * direction;
  h.via = 0.5 * (h.a + h.b) + Vector3d(0, 0, 40 + 40 * u(rng));
  h.t0 = 0.5 + 0.5 * u(rng);
  const double duration = (1.4 + 0.8 * u(rng)) * slower;
  h.d1 = h.d2 = 0.6 * duration;
  h.t1 = h.t0 + 0.4 * duration;
  h.end = h.t1 + h.d2 + 0.5 + 0.5 * u(rng);
  h.tremor = tremor;
  h.scale = scale;
  for (int j = 0; j < 3; ++j) h.freq(j) = 8 + 2 * u(rng), h.phase(j) = 2 * M_PI * u(rng);
  r.noise = noise * scale;
  const double period = 0.01;
  const int n = static_cast<int>(h.end / period);
  auto jitter = [&] { return 1e-3 * std::clamp(n01(rng), -2.0, 2.0); };  // 1 ms sd, at most 2 ms
  r.demo.id = static_cast<int>(seed % 1000);
  r.demo.t.resize(n);
  r.truth_time.resize(n);
  double drift = 0;
  for (int i = 0; i < n; ++i) {
    const double regular = i * period;
    switch (clock) {
      case Clock::exact:
        r.truth_time(i) = r.demo.t(i) = regular;
        break;
      case Clock::stamp_jitter:  // positions taken on a regular clock, stamped late or early
        r.truth_time(i) = regular;
        r.demo.t(i) = regular + jitter();
        break;
      case Clock::sampling_jitter:  // positions taken irregularly, stamped exactly
        r.truth_time(i) = r.demo.t(i) = regular + jitter();
        break;
      case Clock::drifting:  // the rate wanders between 91 and 111 Hz, stamps exact
        r.truth_time(i) = r.demo.t(i) = drift;
        drift += period * (1 + 0.1 * std::sin(2 * M_PI * i / 170.0));
        break;
    }
  }
  r.demo.x.resize(n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 3; ++j) r.demo.x(i, j) = h.at(r.truth_time(i))(j) + r.noise * n01(rng);
  return r;
}

// A sample where the hand moves at 60-100% of its peak speed (so that a dropout there is 25-150 mm).
Index fast_sample(const Recording& r, std::mt19937& rng, int margin) {
  const double peak = r.peak_speed();
  std::vector<Index> fast;
  for (Index i = margin; i + margin < r.demo.samples(); ++i) {
    const double t = r.truth_time(i);
    if ((r.hand.at(t + 1e-3) - r.hand.at(t)).norm() / 1e-3 >= 0.6 * peak) fast.push_back(i);
  }
  return fast[std::uniform_int_distribution<size_t>(0, fast.size() - 1)(rng)];
}

Recording erase(const Recording& r, Index first, Index count, bool renumber_stamps) {
  Recording out = r;
  const Index n = r.demo.samples(), m = n - count;
  out.demo.x.resize(m, 3);
  out.demo.t.resize(m);
  out.truth_time.resize(m);
  for (Index i = 0, k = 0; i < n; ++i) {
    if (i >= first && i < first + count) continue;
    out.demo.x.row(k) = r.demo.x.row(i);
    out.truth_time(k) = r.truth_time(i);
    out.demo.t(k) = renumber_stamps ? r.demo.t(k) : r.demo.t(i);  // a skip keeps stamps running one per sample
    ++k;
  }
  return out;
}

// Samples [first, first + count) missing with the stamps showing it.
Recording with_gap(const Recording& r, Index first, Index count) { return erase(r, first, count, false); }
// Samples missing and the stamps renumbered: the position jumps within one nominal period.
Recording with_skip(const Recording& r, Index first, Index count) { return erase(r, first, count, true); }
// The position frozen at sample first - 1 for `count` samples while the stamps go on, then a jump.
Recording with_hold(const Recording& r, Index first, Index count) {
  Recording out = r;
  for (Index i = first; i < first + count; ++i) out.demo.x.row(i) = r.demo.x.row(first - 1);
  return out;
}
// `count` samples displaced by `offset` (recording units) and back.
Recording with_spike(const Recording& r, Index first, Index count, const Vector3d& offset) {
  Recording out = r;
  for (Index i = first; i < first + count; ++i) out.demo.x.row(i) += offset.transpose();
  return out;
}

// Largest distance of the repaired demo's samples from the clean path at their times (the restored axis is the
// true one: the recording's stamps are exact in these cases).
double worst_error(const Demonstration& repaired, const Recording& r) {
  double worst = 0;
  for (Index i = 0; i < repaired.samples(); ++i)
    worst = std::max(worst,
                     (repaired.x.row(i).transpose() - r.truth(repaired.t(i) - r.demo.t(0) + r.truth_time(0))).norm());
  return worst;
}

// Largest distance of the repaired samples from the clean path as a curve: from the path's nearest point within
// 30 ms of the sample's time. For a skip, whose lost time is restored to whole periods (and whose renumbered
// stamps carry other samples' jitter), a period off in time is not a position off the path.
double worst_path_error(const Demonstration& repaired, const Recording& r) {
  double worst = 0;
  for (Index i = 0; i < repaired.samples(); ++i) {
    const double t = repaired.t(i) - r.demo.t(0) + r.truth_time(0);
    double nearest = std::numeric_limits<double>::infinity();
    for (double dt = -0.03; dt < 0.03; dt += 1e-3) {  // to the chords of the path at 1 ms
      const Vector3d a = r.truth(t + dt), b = r.truth(t + dt + 1e-3), q = repaired.x.row(i).transpose();
      const double s = std::clamp((q - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
      nearest = std::min(nearest, (q - a - s * (b - a)).norm());
    }
    worst = std::max(worst, nearest);
  }
  return worst;
}

// What an interpolation of this recording can be expected to miss, in recording units: the tremor at a filled
// sample and at the two ends of its interval (the fill is pinned to the recorded ends), up to twice its amplitude
// on each of the 3 axes, and 5 sd of the sensor noise. (Measured: at most 2.1 mm where this gives 2.48 mm.)
double fill_bound(const Recording& r) { return 2 * std::sqrt(3.0) * r.hand.tremor * r.hand.scale + 5 * r.noise; }

std::string kinds(const RepairReport& rep) {
  std::string s;
  for (const auto& d : rep.defects) s += std::string(s.empty() ? "" : ", ") + describe(d);
  return s.empty() ? "none" : s;
}

}  // namespace

TEST(Repair, ACleanRecordingWithUniformStampsIsReturnedAsItIs) {
  const Recording r = record(1, 1.0, Clock::exact);
  RepairReport rep;
  const Demonstration d = repair_recording(r.demo, {}, &rep);
  EXPECT_TRUE(rep.defects.empty()) << kinds(rep);
  EXPECT_FALSE(rep.resampled);
  EXPECT_EQ(d.t, r.demo.t);
  EXPECT_EQ(d.x, r.demo.x);
}

TEST(Repair, ACleanJitteredRecordingIsResampledWithinInterpolationErrorOfItself) {
  for (Clock clock : {Clock::sampling_jitter, Clock::drifting}) {
    const Recording r = record(2, 1.0, clock);
    RepairReport rep;
    const Demonstration d = repair_recording(r.demo, {}, &rep);
    EXPECT_TRUE(rep.defects.empty()) << kinds(rep);
    ASSERT_TRUE(rep.resampled);
    // A uniform grid from the first stamp to the last, at (nearest to) the median period.
    EXPECT_EQ(d.t(0), r.demo.t(0));
    EXPECT_EQ(d.t(d.samples() - 1), r.demo.t(r.demo.samples() - 1));
    const VectorXd dt = d.t.tail(d.samples() - 1) - d.t.head(d.samples() - 1);
    EXPECT_LT((dt.array() - rep.period).abs().maxCoeff(), 1e-12);
    EXPECT_NEAR(rep.period, 0.01, clock == Clock::drifting ? 2e-3 : 1e-4);
    // Interpolation between samples of noise sd s stays within 5 s of the clean path (curvature: < 0.01 mm).
    EXPECT_LT(worst_error(d, r), 5 * r.noise);
  }
}

TEST(Repair, StampJitterOnARegularClockBecomesAPositionErrorOfSpeedTimesJitter) {
  // Positions taken every 10 ms, stamps off by up to 2 ms: interpolating on the stamps puts each position
  // where the path was at its stamp, an error up to the peak speed times 2 ms (docs/design.md says why it stays).
  const Recording r = record(3, 1.0, Clock::stamp_jitter);
  RepairReport rep;
  const Demonstration d = repair_recording(r.demo, {}, &rep);
  EXPECT_TRUE(rep.defects.empty()) << kinds(rep);
  EXPECT_NEAR(rep.jitter, 1e-3 * std::sqrt(2.0), 0.5e-3);  // stamp differences: sd sqrt(2) x 1 ms
  EXPECT_LT(worst_error(d, r), r.peak_speed() * 2e-3 + 5 * r.noise);
}

TEST(Repair, NoDefectOnCleanRecordingsWithTremorAndJitter) {
  // False positives are the worst failure: a dropout invented on a clean recording moves its samples.
  const int cases = test::case_count(50);
  const Clock clocks[] = {Clock::exact, Clock::stamp_jitter, Clock::sampling_jitter, Clock::drifting};
  for (int k = 0; k < cases; ++k) {
    const unsigned seed = 100 + static_cast<unsigned>(k);
    for (double scale : {1.0, 0.001}) {
      const Recording r = record(seed, scale, clocks[k % 4]);
      RepairReport rep;
      (void)repair_recording(r.demo, {}, &rep);
      EXPECT_TRUE(rep.defects.empty()) << "seed " << seed << " scale " << scale << ": " << kinds(rep);
    }
    // Slow and noisy too: a fifth of the speed (peak 0.06-0.12 m/s) with 0.3 mm noise and 1 mm tremor.
    const Recording slow = record(seed, 1.0, clocks[k % 4], 1.0, 0.3, 5);
    RepairReport rep;
    (void)repair_recording(slow.demo, {}, &rep);
    EXPECT_TRUE(rep.defects.empty()) << "slow, seed " << seed << ": " << kinds(rep);
  }
}

// Each kind injected on recordings with tremor, noise and exact stamps (so the clean path at the restored time
// is the expectation), at a fast sample, 3-15 samples long (spikes: 1-15 samples displaced by 25-150 mm).
struct Injected {
  Recording recording;
  DefectKind kind;
  Index index;  // where the report must place it
  int samples;
};

Injected inject(DefectKind kind, unsigned seed, double scale) {
  std::mt19937 rng(seed * 7 + 1);
  const Recording clean = record(seed, scale, Clock::sampling_jitter);
  const Index at = fast_sample(clean, rng, 40);
  const int count = std::uniform_int_distribution<int>(3, 15)(rng);
  switch (kind) {
    case DefectKind::gap:
      return {with_gap(clean, at, count), kind, at, count};
    case DefectKind::skip:
      return {with_skip(clean, at, count), kind, at, count};
    case DefectKind::hold:
      return {with_hold(clean, at, count), kind, at, count};
    case DefectKind::spike: {
      const int displaced = std::uniform_int_distribution<int>(1, 15)(rng);
      std::normal_distribution<double> n01(0, 1);
      const Vector3d offset = Vector3d(n01(rng), n01(rng), n01(rng)).normalized() *
                              std::uniform_real_distribution<double>(25, 150)(rng) * scale;
      return {with_spike(clean, at, displaced, offset), kind, at, displaced};
    }
  }
  return {clean, kind, at, count};
}

class RepairKind : public ::testing::TestWithParam<DefectKind> {};

TEST_P(RepairKind, IsFoundWhereItIsAndRepairedWithinTheInterpolationBound) {
  const DefectKind kind = GetParam();
  int exact_time = 0, skips = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const double scale = seed % 2 ? 1.0 : 0.001;
    const Injected in = inject(kind, seed, scale);
    const Recording& r = in.recording;
    RepairReport rep;
    const Demonstration d = repair_recording(r.demo, {}, &rep);
    SCOPED_TRACE(::testing::Message() << defect_name(kind) << ", seed " << seed << ", scale " << scale << ": "
                                      << kinds(rep));
    ASSERT_EQ(rep.defects.size(), 1u);
    const Defect& f = rep.defects[0];
    EXPECT_EQ(f.kind, kind);
    EXPECT_EQ(f.index, in.index);
    EXPECT_EQ(f.time, r.demo.t(in.index));
    if (kind == DefectKind::skip) {
      // The lost time restored from the speed on both sides, in whole periods: within one sample.
      EXPECT_NEAR(f.samples, in.samples, 1);
      exact_time += f.samples == in.samples;
      ++skips;
      // The restored axis: the demo lasts as long as the hand moved (the true times of its first and last samples).
      EXPECT_NEAR(d.t(d.samples() - 1) - d.t(0), r.truth_time(r.truth_time.size() - 1) - r.truth_time(0), 0.0151);
      EXPECT_LT(worst_path_error(d, r), fill_bound(r));
    } else {
      EXPECT_EQ(f.samples, in.samples);
      EXPECT_EQ(d.t(d.samples() - 1), r.demo.t(r.demo.samples() - 1));
      EXPECT_LT(worst_error(d, r), fill_bound(r));
    }
  }
  // With 0.5 mm of tremor the lost time is exact in about 85% of draws (measured over 200: 169), within one period
  // in 97% (docs/design.md).
  if (skips) {
    EXPECT_GE(exact_time, skips * 3 / 4) << exact_time << " of " << skips << " skips' time exact";
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, RepairKind,
                         ::testing::Values(DefectKind::gap, DefectKind::skip, DefectKind::hold, DefectKind::spike),
                         [](const auto& info) { return std::string(defect_name(info.param)); });

TEST(Repair, TheSameDecisionsInMillimetresAndInMetres) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const DefectKind kind = static_cast<DefectKind>(seed % 4);
    Injected in = inject(kind, seed, 1.0);
    Demonstration metres = in.recording.demo;
    metres.x *= 0.001;
    RepairReport mm, m;
    const Demonstration a = repair_recording(in.recording.demo, {}, &mm);
    const Demonstration b = repair_recording(metres, {}, &m);
    ASSERT_EQ(mm.defects.size(), m.defects.size()) << kinds(mm) << " | " << kinds(m);
    for (size_t k = 0; k < mm.defects.size(); ++k) {
      EXPECT_EQ(mm.defects[k].kind, m.defects[k].kind);
      EXPECT_EQ(mm.defects[k].index, m.defects[k].index);
      EXPECT_EQ(mm.defects[k].samples, m.defects[k].samples);
      EXPECT_NEAR(mm.defects[k].size * 0.001, m.defects[k].size, 1e-12 * mm.defects[k].size);
    }
    ASSERT_EQ(a.samples(), b.samples());
    EXPECT_LT((a.t - b.t).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((a.x * 0.001 - b.x).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Repair, SeveralDefectsInOneRecordingAreEachFound) {
  std::mt19937 rng(5);
  Recording r = record(5, 1.0, Clock::exact);
  // Holes far apart in the fast part: a spike early, then a hold, then a skip (indices of the recording as given).
  const Index n = r.demo.samples();
  Index first = n, last = 0;
  const double peak = r.peak_speed();
  for (Index i = 0; i < n; ++i)
    if ((r.hand.at(r.truth_time(i) + 1e-3) - r.hand.at(r.truth_time(i))).norm() / 1e-3 >= 0.5 * peak)
      first = std::min(first, i), last = std::max(last, i);
  ASSERT_GT(last - first, 60);
  const Index spike = first + 2, hold = (first + last) / 2, skip = last - 8;
  r = with_skip(with_hold(with_spike(r, spike, 2, Vector3d(60, -40, 20)), hold, 6), skip, 5);
  RepairReport rep;
  const Demonstration d = repair_recording(r.demo, {}, &rep);
  ASSERT_EQ(rep.defects.size(), 3u) << kinds(rep);
  EXPECT_EQ(rep.defects[0].kind, DefectKind::spike);
  EXPECT_EQ(rep.defects[0].index, spike);
  EXPECT_EQ(rep.defects[1].kind, DefectKind::hold);
  EXPECT_EQ(rep.defects[1].index, hold);
  EXPECT_EQ(rep.defects[2].kind, DefectKind::skip);
  EXPECT_EQ(rep.defects[2].index, skip);
  EXPECT_EQ(rep.defects[2].samples, 5);
  EXPECT_LT(worst_path_error(d, r), fill_bound(r));
}

TEST(Repair, WithoutResamplingTheRemovedSamplesAreFilledAtTheirOwnTimes) {
  const Injected in = inject(DefectKind::hold, 3, 1.0);
  RepairParams p;
  p.resample = false;
  RepairReport rep;
  const Demonstration d = repair_recording(in.recording.demo, p, &rep);
  ASSERT_EQ(rep.defects.size(), 1u);
  EXPECT_FALSE(rep.resampled);
  EXPECT_EQ(d.t, in.recording.demo.t);  // a hold's stamps were right
  for (Index i = 0; i < d.samples(); ++i)
    if (i < in.index || i >= in.index + in.samples) {
      EXPECT_EQ(d.x.row(i), in.recording.demo.x.row(i));
    }
  EXPECT_LT(worst_error(d, in.recording), fill_bound(in.recording));
  // A skip without resampling gets its lost samples back, one per period.
  const Injected skip = inject(DefectKind::skip, 4, 1.0);
  const Demonstration s = repair_recording(skip.recording.demo, p, &rep);
  ASSERT_EQ(rep.defects.size(), 1u);
  EXPECT_EQ(s.samples(), skip.recording.demo.samples() + rep.defects[0].samples);
}

TEST(Repair, AGapTooLongToInterpolateRefusesTheDemoNamingItAndTheTime) {
  Recording r = record(7, 1.0, Clock::exact);
  r.demo.id = 4;
  const Index n = r.demo.samples(), at = n / 3, count = n / 4;
  const Recording g = with_gap(r, at, count);
  try {
    (void)repair_recording(g.demo);
    FAIL() << "a gap of a quarter of the demo was interpolated";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("demo 4: the gap at t = [0-9.]+ s leaves [0-9.]+ s to "
                                                       "interpolate, more than 20% of the demo's [0-9.]+ s")))
        << e.what();
  }
  RepairParams generous;
  generous.max_fill_share = 0.5;
  RepairReport rep;
  (void)repair_recording(g.demo, generous, &rep);
  ASSERT_EQ(rep.defects.size(), 1u);
  EXPECT_EQ(rep.defects[0].kind, DefectKind::gap);
  EXPECT_THROW((void)repair_recording(g.demo, RepairParams{.gap_factor = 1.0}), InvalidArgument);
}

TEST(Repair, AJumpAgainstTheMotionThatStaysIsRefused) {
  // Neither lost samples (the motion runs the other way), nor a spike (it does not come back): not repairable.
  Recording r = record(8, 1.0, Clock::exact);
  r.demo.id = 6;
  std::mt19937 rng(8);
  const Index at = fast_sample(r, rng, 40);
  const Vector3d motion = (r.hand.at(r.truth_time(at) + 1e-3) - r.hand.at(r.truth_time(at))).normalized();
  for (Index i = at; i < r.demo.samples(); ++i) r.demo.x.row(i) -= 50 * motion.transpose();
  try {
    (void)repair_recording(r.demo);
    FAIL() << "a 50 mm jump against the motion was repaired";
  } catch (const InvalidArgument& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("demo 6: a jump of 4[0-9.]+ units at t = [0-9.]+ s that the "
                                                       "motion around it does not explain")))
        << e.what();
  }
}

TEST(Repair, PreprocessRepairsFirstAndReportsEachDemo) {
  Demonstrations demos;
  demos.names = {"x", "y", "z"};
  Injected skip = inject(DefectKind::skip, 11, 1.0);
  skip.recording.demo.id = 3;
  demos.demos = {record(12, 1.0, Clock::exact).demo, skip.recording.demo, record(13, 1.0, Clock::exact).demo};
  demos.demos[0].id = 1;
  demos.demos[2].id = 5;
  PreprocessReport report;
  const Demonstrations p = preprocess(demos, {}, &report);
  ASSERT_EQ(report.repairs.size(), 3u);
  EXPECT_TRUE(report.repairs[0].defects.empty());
  ASSERT_EQ(report.repairs[1].defects.size(), 1u);
  const std::vector<std::string> lines = report.lines(demos.names);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_TRUE(std::regex_match(lines[0], std::regex("demo 3: skip at t = [0-9]+\\.[0-9]{2} s \\([0-9.]+ units in one "
                                                    "sample\\): [0-9]+ samples' time restored \\([0-9.]+ s\\), "
                                                    "interpolated")))
      << lines[0];
  EXPECT_TRUE(std::regex_search(lines[1], std::regex("^repaired recordings: 1 defect in 1 of 3 demos \\(1 skip\\); "
                                                     "1 of 3 resampled")))
      << lines[1];
  // The repaired demo got its lost samples back; the clean ones were left as they were.
  EXPECT_EQ(report.repairs[1].samples_out, report.repairs[1].samples_in + report.repairs[1].defects[0].samples);
  EXPECT_EQ(report.repairs[0].samples_out, report.repairs[0].samples_in);
  EXPECT_FALSE(report.repairs[0].resampled);
  EXPECT_EQ(p.demos.size(), 3u);
  PreprocessOptions off;
  off.repair = off.smooth = off.trim = off.align_goal = false;
  PreprocessReport none;
  const Demonstrations same = preprocess(demos, off, &none);
  EXPECT_TRUE(none.repairs.empty());
  EXPECT_EQ(same.demos[1].x, demos.demos[1].x);
}
