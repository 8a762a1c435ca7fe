// The kinesthetic generator's artefacts of a real recording: hand tremor, timestamp jitter, sample dropouts
// (gap, skip, hold, spike), a length unit; each measured as it is specified, and all off by default.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <set>

#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/io/kinesthetic.hpp"
#include "lspbd/task/task.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using Eigen::Vector3d;

namespace {
const std::vector<std::string> kNames{"x", "y", "z"};
const std::filesystem::path kPaperTask = std::filesystem::path(LSPBD_EXAMPLES_DIR) / "paper_task.yaml";
// `lspbd generate-demos --task examples/paper_task.yaml --seed 3`, written by the code before the artefacts
// existed (commit 5418631, Release build, -march=x86-64-v3).
const std::filesystem::path kPaperSeed3 = std::filesystem::path(LSPBD_TEST_DATA_DIR) / "kinesthetic_paper_seed3.csv";

// A 3-D reach of about 500 mm over a via point at a realistic hand speed, in mm, 100 Hz; no artefact.
KinestheticGenerator reach() {
  KinestheticGenerator g;
  g.paths = {{{0, 0, 0}, {150, 120, 180}, {350, 260, 120}, {480, 300, 0}},
             {{20, -40, 10}, {160, 90, 170}, {360, 240, 110}, {480, 300, 0}},
             {{-30, 30, 0}, {140, 140, 190}, {340, 270, 130}, {480, 300, 0}}};
  g.speed = 250;
  g.ramp = 0.6;
  g.via_jitter = Vector3d(5, 5, 5);
  g.noise = 0.2;
  g.tremble = {4, 2};
  g.tremble_duration = 0.4;
  g.hold = 0.3;
  return g;
}

double sd(const Eigen::VectorXd& v) { return std::sqrt((v.array() - v.mean()).square().mean()); }

// |DFT|^2 of v at frequency f (Hz), sampling period dt.
double power_at(const Eigen::VectorXd& v, double f, double dt) {
  std::complex<double> s = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += v(i) * std::polar(1.0, -2 * M_PI * f * dt * static_cast<double>(i));
  return std::norm(s);
}

double step(const Demonstration& d, Eigen::Index i) { return (d.x.row(i) - d.x.row(i - 1)).norm(); }

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The median step length over the 10 samples before i - 1 and after i + 1 (excluding the step into i).
double neighbours_step(const Demonstration& d, Eigen::Index i, Eigen::Index skip_from, Eigen::Index skip_to) {
  std::vector<double> s;
  for (Eigen::Index j = std::max<Eigen::Index>(1, i - 12); j < std::min(d.samples(), i + 12); ++j)
    if (j < skip_from || j > skip_to) s.push_back(step(d, j));
  return median(s);
}
}  // namespace

TEST(Kinesthetic, EveryArtefactIsOffByDefault) {
  const KinestheticGenerator g;
  EXPECT_EQ(g.tremor, 0.0);
  EXPECT_EQ(g.timestamp_jitter, 0.0);
  EXPECT_EQ(g.dropouts, 0);
  EXPECT_EQ(g.length_scale, 1.0);
  const Task t = load_task(kPaperTask);
  EXPECT_EQ(t.demos.generator->tremor, 0.0);
  EXPECT_EQ(t.demos.generator->timestamp_jitter, 0.0);
  EXPECT_EQ(t.demos.generator->dropouts, 0);
  EXPECT_EQ(t.demos.generator->length_scale, 1.0);
  const auto r = generate_recording(reach(), 4, kNames);
  for (size_t k = 0; k < r.demos.demos.size(); ++k) {
    const auto& d = r.demos.demos[k];
    EXPECT_TRUE(r.dropouts[k].empty());
    EXPECT_EQ(d.t, Eigen::VectorXd::LinSpaced(d.samples(), 0.0, static_cast<double>(d.samples() - 1) * 0.01));
  }
}

// The draws of the code before the artefacts, compared value by value. Bit for bit in the configuration
// the reference was written in (optimised, with FMA); another one may contract multiply-adds differently
// (see Task.GeneratorIsSeeded; the sanitizers build at -O2), which moves the last bits, never more.
TEST(Kinesthetic, ExistingSeedsDrawWhatTheyDrewBefore) {
  const Task t = load_task(kPaperTask);
  const Demonstrations before = read_demonstrations_csv(kPaperSeed3);
  KinestheticGenerator off = *t.demos.generator;  // the new keys given, at values that change nothing
  off.dropout_kind = DropoutKind::Spike;
  off.dropout_samples = {4, 4};
  off.spike_offset = {1, 2};
  for (const auto& g : {*t.demos.generator, off}) {
    const Demonstrations now = generate_demonstrations(g, 3, t.demos.columns);
    ASSERT_EQ(now.demos.size(), before.demos.size());
    for (size_t k = 0; k < now.demos.size(); ++k) {
      ASSERT_EQ(now.demos[k].samples(), before.demos[k].samples());
#if defined(__OPTIMIZE__) && defined(__FMA__) && !defined(__SANITIZE_ADDRESS__)
      EXPECT_EQ(now.demos[k].t, before.demos[k].t) << "demo " << k + 1;
      EXPECT_EQ(now.demos[k].x, before.demos[k].x) << "demo " << k + 1;
#else
      EXPECT_LT((now.demos[k].t - before.demos[k].t).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((now.demos[k].x - before.demos[k].x).cwiseAbs().maxCoeff(), 1e-9);
#endif
    }
  }
}

TEST(Kinesthetic, TimestampJitterHasItsSdAndStaysIncreasing) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 5, kNames);
  g.timestamp_jitter = 0.0015;
  const auto jit = generate_demonstrations(g, 5, kNames);
  for (size_t k = 0; k < jit.demos.size(); ++k) {
    const auto& d = jit.demos[k];
    EXPECT_EQ(d.x, clean.demos[k].x) << "the positions are those of the true times";
    EXPECT_EQ(d.t(0), 0.0);
    const Eigen::VectorXd err = d.t - clean.demos[k].t;
    EXPECT_NEAR(sd(err), 0.0015, 0.0015 * 0.12) << "demo " << k + 1;
    EXPECT_LT(std::abs(err.mean()), 0.0003);
    const Eigen::VectorXd dt = d.t.tail(d.samples() - 1) - d.t.head(d.samples() - 1);
    EXPECT_GE(dt.minCoeff(), 0.2 * 0.01 - 1e-15);
  }
  // A jitter as large as the period: the clamp keeps every step >= 0.2 periods.
  g.timestamp_jitter = 0.01;
  for (const auto& d : generate_demonstrations(g, 5, kNames).demos) {
    const Eigen::VectorXd dt = d.t.tail(d.samples() - 1) - d.t.head(d.samples() - 1);
    EXPECT_GE(dt.minCoeff(), 0.2 * 0.01 - 1e-15);
    Demonstrations one;
    one.names = kNames;
    one.demos = {d};
    EXPECT_NO_THROW(one.validate());
  }
}

TEST(Kinesthetic, TremorIsAt6To12HzWithItsSdAllAlong) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 6, kNames);
  g.tremor = 0.5;
  const auto shaky = generate_demonstrations(g, 6, kNames);
  double variance = 0;
  int count = 0;
  for (size_t k = 0; k < shaky.demos.size(); ++k) {
    const auto& d = shaky.demos[k];
    ASSERT_EQ(d.t, clean.demos[k].t);
    const Eigen::MatrixXd tremor = d.x - clean.demos[k].x;  // the streams are independent: this is the tremor
    for (Eigen::Index a = 0; a < 3; ++a) {
      const Eigen::VectorXd v = tremor.col(a);
      variance += sd(v) * sd(v);
      ++count;
      EXPECT_GT(sd(v), 0.5 * 0.5);
      EXPECT_LT(sd(v), 1.6 * 0.5);
      // All along: in the first, middle and last fifth (the last sample too).
      const Eigen::Index fifth = v.size() / 5;
      for (Eigen::Index from : {Eigen::Index{0}, 2 * fifth, v.size() - fifth})
        EXPECT_GT(sd(v.segment(from, fifth)), 0.2 * 0.5) << "demo " << k + 1 << " axis " << a << " from " << from;
      EXPECT_NE(v(v.size() - 1), 0.0);
      // The spectrum: its peak is in 6-12 Hz, and so is nearly all of its power (0.25 Hz bins to 50 Hz).
      double peak_f = 0, peak = 0, in_band = 0, total = 0;
      for (double f = 0.25; f <= 50.0; f += 0.25) {
        const double p = power_at(v, f, 0.01);
        total += p;
        if (f >= 5.5 && f <= 12.5) in_band += p;
        if (p > peak) peak = p, peak_f = f;
      }
      EXPECT_GE(peak_f, 6.0 - 0.25);
      EXPECT_LE(peak_f, 12.0 + 0.25);
      EXPECT_GT(in_band / total, 0.8);
    }
    // The recording itself: the tremor's band stands out of its spectrum of fast changes (steps).
    const Eigen::MatrixXd dx = d.x.bottomRows(d.samples() - 1) - d.x.topRows(d.samples() - 1);
    const Eigen::MatrixXd dc = clean.demos[k].x.bottomRows(d.samples() - 1) - clean.demos[k].x.topRows(d.samples() - 1);
    double band = 0, band_clean = 0;
    for (double f = 6.0; f <= 12.0; f += 0.25)
      band += power_at(dx.col(1), f, 0.01), band_clean += power_at(dc.col(1), f, 0.01);
    EXPECT_GT(band, 5 * band_clean);
  }
  EXPECT_NEAR(std::sqrt(variance / count), 0.5, 0.5 * 0.2);
}

TEST(Kinesthetic, GapDropoutsShowInTheTimestamps) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 7, kNames);
  g.dropouts = 2;
  g.dropout_samples = {5, 5};
  g.dropout_kind = DropoutKind::Gap;
  const auto r = generate_recording(g, 7, kNames);
  for (size_t k = 0; k < r.demos.demos.size(); ++k) {
    const auto& d = r.demos.demos[k];
    ASSERT_EQ(r.dropouts[k].size(), 2u);
    EXPECT_EQ(d.samples(), clean.demos[k].samples() - 10);
    int gaps = 0;
    for (Eigen::Index i = 1; i < d.samples(); ++i) {
      const double dt = d.t(i) - d.t(i - 1);
      if (dt > 0.015) {
        EXPECT_NEAR(dt, 6 * 0.01, 1e-9);  // 5 missing samples: 6 periods
        ++gaps;
      } else {
        EXPECT_NEAR(dt, 0.01, 1e-9);
      }
    }
    EXPECT_EQ(gaps, 2);
    for (const auto& p : r.dropouts[k]) {
      EXPECT_EQ(p.kind, DropoutKind::Gap);
      EXPECT_NEAR(d.t(p.sample) - d.t(p.sample - 1), 0.06, 1e-9);
      EXPECT_GT(step(d, p.sample), 3 * neighbours_step(d, p.sample, p.sample, p.sample));
    }
  }
}

TEST(Kinesthetic, SkipDropoutsJumpWithinOnePeriod) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 8, kNames);
  g.dropouts = 2;
  g.dropout_samples = {8, 12};
  g.dropout_kind = DropoutKind::Skip;
  const auto r = generate_recording(g, 8, kNames);
  for (size_t k = 0; k < r.demos.demos.size(); ++k) {
    const auto& d = r.demos.demos[k];
    ASSERT_EQ(r.dropouts[k].size(), 2u);
    const int missing = r.dropouts[k][0].samples + r.dropouts[k][1].samples;
    EXPECT_EQ(d.samples(), clean.demos[k].samples() - missing);
    // No timestamp shows it: uniform, and the recording shorter by the missing samples.
    const Eigen::VectorXd uniform =
        Eigen::VectorXd::LinSpaced(d.samples(), 0.0, static_cast<double>(d.samples() - 1) * 0.01);
    EXPECT_LT((d.t - uniform).cwiseAbs().maxCoeff(), 1e-12);
    for (const auto& p : r.dropouts[k]) {
      EXPECT_EQ(p.kind, DropoutKind::Skip);
      EXPECT_GE(p.samples, 8);
      EXPECT_LE(p.samples, 12);
      EXPECT_NEAR(d.t(p.sample) - d.t(p.sample - 1), 0.01, 1e-12);
      // The jump within one period: the missing samples' way and one step more.
      EXPECT_GT(step(d, p.sample), 0.6 * (p.samples + 1) * neighbours_step(d, p.sample, p.sample, p.sample));
    }
  }
}

TEST(Kinesthetic, HoldDropoutsFreezeThenJump) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 9, kNames);
  g.dropouts = 3;
  g.dropout_samples = {3, 15};
  g.dropout_kind = DropoutKind::Hold;
  const auto r = generate_recording(g, 9, kNames);
  for (size_t k = 0; k < r.demos.demos.size(); ++k) {
    const auto& d = r.demos.demos[k];
    ASSERT_EQ(r.dropouts[k].size(), 3u);
    EXPECT_EQ(d.t, clean.demos[k].t);  // the timestamps go on
    // The frozen runs: exactly the dropouts' samples equal the sample before them.
    std::set<Eigen::Index> frozen;
    for (Eigen::Index i = 1; i < d.samples() - 1; ++i)  // (the hold at the end: its noise differs per sample)
      if (d.x.row(i) == d.x.row(i - 1)) frozen.insert(i);
    std::set<Eigen::Index> expected;
    for (const auto& p : r.dropouts[k]) {
      EXPECT_EQ(p.kind, DropoutKind::Hold);
      EXPECT_GE(p.samples, 3);
      EXPECT_LE(p.samples, 15);
      for (Eigen::Index i = p.sample; i < p.sample + p.samples; ++i) expected.insert(i);
      const Eigen::Index after = p.sample + p.samples;  // then it jumps back onto the path
      EXPECT_EQ(d.x.row(after), clean.demos[k].x.row(after));
      EXPECT_GT(step(d, after), 0.6 * (p.samples + 1) * neighbours_step(d, after, p.sample, after));
    }
    EXPECT_EQ(frozen, expected);
    EXPECT_EQ((d.x - clean.demos[k].x).rowwise().norm().cwiseSign().sum(), static_cast<double>(expected.size()));
  }
}

TEST(Kinesthetic, SpikeDropoutsAreDisplacedThenBack) {
  KinestheticGenerator g = reach();
  const auto clean = generate_demonstrations(g, 10, kNames);
  g.dropouts = 2;
  g.dropout_samples = {3, 6};
  g.dropout_kind = DropoutKind::Spike;
  g.spike_offset = {40, 90};
  const auto r = generate_recording(g, 10, kNames);
  for (size_t k = 0; k < r.demos.demos.size(); ++k) {
    const auto& d = r.demos.demos[k];
    EXPECT_EQ(d.t, clean.demos[k].t);
    const Eigen::MatrixXd off = d.x - clean.demos[k].x;
    int displaced = 0;
    for (const auto& p : r.dropouts[k]) {
      EXPECT_EQ(p.kind, DropoutKind::Spike);
      const Eigen::RowVector3d o = off.row(p.sample);
      EXPECT_GE(o.norm(), 40 - 1e-9);
      EXPECT_LE(o.norm(), 90 + 1e-9);
      for (Eigen::Index i = p.sample; i < p.sample + p.samples; ++i, ++displaced)
        EXPECT_LT((off.row(i) - o).norm(), 1e-9);  // one offset for the run
      EXPECT_EQ(off.row(p.sample - 1).norm(), 0.0);
      EXPECT_EQ(off.row(p.sample + p.samples).norm(), 0.0);  // then back
      EXPECT_GT(step(d, p.sample), 30.0);
    }
    EXPECT_EQ(off.rowwise().norm().cwiseSign().sum(), displaced);  // nothing else moved
  }
}

TEST(Kinesthetic, MixedDropoutsDrawEveryKindInTheMovingPart) {
  KinestheticGenerator g = reach();
  g.dropouts = 2;
  g.dropout_samples = {3, 15};
  g.tremor = 0.5;
  g.timestamp_jitter = 0.001;
  std::set<DropoutKind> kinds;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    KinestheticGenerator clean_g = g;
    clean_g.dropouts = 0;
    const auto clean = generate_demonstrations(clean_g, seed, kNames);
    const auto r = generate_recording(g, seed, kNames);
    for (size_t k = 0; k < r.demos.demos.size(); ++k) {
      const auto& d = r.demos.demos[k];
      const auto& c = clean.demos[k];
      // The clean recording's peak speed (steps over 5 samples: the noise averaged out).
      double peak = 0;
      for (Eigen::Index i = 5; i < c.samples(); ++i) peak = std::max(peak, (c.x.row(i) - c.x.row(i - 5)).norm() / 0.05);
      ASSERT_EQ(r.dropouts[k].size(), 2u);
      Eigen::Index removed = 0;
      for (const auto& p : r.dropouts[k]) {
        kinds.insert(p.kind);
        EXPECT_GE(p.samples, 3);
        EXPECT_LE(p.samples, 15);
        const bool gone = p.kind == DropoutKind::Gap || p.kind == DropoutKind::Skip;
        // Where it starts in the clean recording (the written rows are shifted by the samples removed
        // before it): in the moving part, at >= 20% of the peak speed.
        const Eigen::Index at = p.sample + removed;
        const double speed = (c.x.row(at + 2) - c.x.row(at - 3)).norm() / 0.05;
        EXPECT_GT(speed, 0.2 * peak) << "seed " << seed << " demo " << k + 1 << " " << to_string(p.kind);
        EXPECT_LT(at + p.samples, c.samples() - 2 * 40 - 30);  // not in the two re-aims or the final hold
        const double dt = d.t(p.sample) - d.t(p.sample - 1);
        if (p.kind == DropoutKind::Gap) EXPECT_GT(dt, (p.samples + 0.5) * 0.01);
        if (p.kind != DropoutKind::Gap) EXPECT_LT(dt, 0.02);
        if (p.kind == DropoutKind::Hold) EXPECT_EQ(d.x.row(p.sample), d.x.row(p.sample - 1));
        if (p.kind == DropoutKind::Spike) EXPECT_GE(step(d, p.sample), 25.0 - 5.0);
        if (gone) removed += p.samples;
      }
      EXPECT_EQ(d.samples() + removed, c.samples());
    }
  }
  EXPECT_EQ(kinds, (std::set<DropoutKind>{DropoutKind::Gap, DropoutKind::Skip, DropoutKind::Hold, DropoutKind::Spike}));
}

TEST(Kinesthetic, LengthScaleScalesEveryPositionExactly) {
  KinestheticGenerator g = reach();
  g.tremor = 0.6;
  g.timestamp_jitter = 0.0015;
  g.dropouts = 2;
  const auto mm = generate_recording(g, 11, kNames);
  g.length_scale = 0.001;
  const auto m = generate_recording(g, 11, kNames);
  ASSERT_EQ(mm.demos.demos.size(), m.demos.demos.size());
  for (size_t k = 0; k < m.demos.demos.size(); ++k) {
    EXPECT_EQ(m.demos.demos[k].t, mm.demos.demos[k].t);
    EXPECT_EQ(m.demos.demos[k].x, (mm.demos.demos[k].x * 0.001).eval());
    ASSERT_EQ(m.dropouts[k].size(), mm.dropouts[k].size());
    for (size_t j = 0; j < m.dropouts[k].size(); ++j) {
      EXPECT_EQ(m.dropouts[k][j].kind, mm.dropouts[k][j].kind);
      EXPECT_EQ(m.dropouts[k][j].sample, mm.dropouts[k][j].sample);
    }
  }
  // Through the CSV text (shortest round-trip form): still exact.
  test::TempDir dir;
  write_demonstrations_csv(dir.path() / "m.csv", m.demos);
  const auto back = read_demonstrations_csv(dir.path() / "m.csv");
  for (size_t k = 0; k < m.demos.demos.size(); ++k) EXPECT_EQ(back.demos[k].x, m.demos.demos[k].x);
}

TEST(Kinesthetic, ArtefactsAreSeededAndIndependent) {
  KinestheticGenerator g = reach();
  g.tremor = 0.5;
  g.timestamp_jitter = 0.001;
  g.dropouts = 1;
  const auto a = generate_recording(g, 12, kNames), b = generate_recording(g, 12, kNames);
  const auto c = generate_recording(g, 13, kNames);
  for (size_t k = 0; k < a.demos.demos.size(); ++k) {
    EXPECT_EQ(a.demos.demos[k].t, b.demos.demos[k].t);
    EXPECT_EQ(a.demos.demos[k].x, b.demos.demos[k].x);
    EXPECT_NE(a.demos.demos[k].x.row(5), c.demos.demos[k].x.row(5));
  }
  // The kind alone changes nothing but the kind: the same dropouts at the same samples.
  g.dropout_kind = DropoutKind::Hold;
  const auto hold = generate_recording(g, 12, kNames);
  g.dropout_kind = DropoutKind::Spike;
  const auto spike = generate_recording(g, 12, kNames);
  for (size_t k = 0; k < hold.dropouts.size(); ++k) {
    EXPECT_EQ(hold.dropouts[k][0].sample, spike.dropouts[k][0].sample);
    EXPECT_EQ(hold.dropouts[k][0].samples, spike.dropouts[k][0].samples);
  }
}

TEST(Kinesthetic, RefusesArtefactsOutOfRange) {
  KinestheticGenerator g = reach();
  auto refused = [&](auto change) {
    KinestheticGenerator h = g;
    change(h);
    EXPECT_THROW((void)generate_demonstrations(h, 1, kNames), InvalidArgument);
  };
  refused([](auto& h) { h.tremor = -1; });
  refused([](auto& h) { h.timestamp_jitter = NAN; });
  refused([](auto& h) { h.dropouts = -1; });
  refused([](auto& h) { h.dropout_samples = {0, 3}; });
  refused([](auto& h) { h.dropout_samples = {5, 3}; });
  refused([](auto& h) { h.spike_offset = {5, 3}; });
  refused([](auto& h) { h.length_scale = 0; });
  refused([](auto& h) { h.dropouts = 200; });  // no room in the moving part
  EXPECT_EQ(dropout_kind_from_string("skip"), DropoutKind::Skip);
  EXPECT_THROW((void)dropout_kind_from_string("wobble"), InvalidArgument);
}

TEST(Kinesthetic, TaskFileKeys) {
  test::TempDir dir;
  const std::string head = R"(name: t
tool: {diameter: 10}
starts: {list: [[0, 0, 0]]}
model: {type: stable-ds1}
demonstrations:
  file: d.csv
  generator:
    paths: [[[0, 0, 0], [200, 100, 50], [400, 0, 0]]]
    speed: 200
)";
  const auto t = load_task(dir.write_text("a.yaml", head + R"(    tremor: 0.4
    timestamp_jitter: 0.002
    dropouts: 2
    dropout_samples: [4, 9]
    dropout_kind: skip
    spike_offset: [10, 20]
    length_scale: 0.001
)"),
                           TaskLoad::AllowMissingDemos);
  const KinestheticGenerator& g = *t.demos.generator;
  EXPECT_EQ(g.tremor, 0.4);
  EXPECT_EQ(g.timestamp_jitter, 0.002);
  EXPECT_EQ(g.dropouts, 2);
  EXPECT_EQ(g.dropout_samples, (std::array<int, 2>{4, 9}));
  EXPECT_EQ(g.dropout_kind, DropoutKind::Skip);
  EXPECT_EQ(g.spike_offset, (std::array<double, 2>{10, 20}));
  EXPECT_EQ(g.length_scale, 0.001);
  const auto one = load_task(dir.write_text("b.yaml", head + "    dropout_samples: 5\n    spike_offset: 30\n"),
                             TaskLoad::AllowMissingDemos);
  EXPECT_EQ(one.demos.generator->dropout_samples, (std::array<int, 2>{5, 5}));
  EXPECT_EQ(one.demos.generator->spike_offset, (std::array<double, 2>{30, 30}));
  for (const std::string bad :
       {"    dropout_kind: wobble\n", "    dropout_samples: [9, 4]\n", "    dropout_samples: [0, 4]\n",
        "    dropout_samples: [1, 2, 3]\n", "    dropouts: 1.5\n", "    length_scale: 0\n", "    tremor: -1\n",
        "    spike_offset: [3, 1]\n"})
    EXPECT_THROW((void)load_task(dir.write_text("bad.yaml", head + bad), TaskLoad::AllowMissingDemos), InputError)
        << bad;
}
