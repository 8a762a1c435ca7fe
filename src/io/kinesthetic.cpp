#include "lspbd/io/kinesthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

// The random stream of one artefact of demonstration d: independent of the path's stream and of the other
// artefacts', so turning one on changes nothing else.
enum Stream : std::uint32_t { kTremor = 1, kJitter = 2, kDropouts = 3 };
std::mt19937_64 artefact_stream(unsigned seed, size_t d, Stream what) {
  std::seed_seq s{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(d),
                  static_cast<std::uint32_t>(static_cast<std::uint64_t>(d) >> 32), static_cast<std::uint32_t>(what),
                  0x6b696e65u};
  return std::mt19937_64(s);
}

// Hand tremor on every row of x (times t, s): 2 or 3 sinusoids at 6-12 Hz shared by the axes, each axis
// with its own amplitudes and phases, scaled to the sd `sd` per axis.
void add_tremor(Eigen::MatrixXd& x, const Eigen::VectorXd& t, double sd, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int k_count = uniform(rng) < 0.5 ? 2 : 3;
  double freq[3];
  for (int k = 0; k < k_count; ++k) freq[k] = 6.0 + 6.0 * uniform(rng);
  for (Eigen::Index a = 0; a < x.cols(); ++a) {
    double amp[3], phase[3], power = 0;
    for (int k = 0; k < k_count; ++k) {
      amp[k] = 0.5 + 0.5 * uniform(rng);
      phase[k] = 2 * M_PI * uniform(rng);
      power += amp[k] * amp[k] / 2;  // the variance of amp sin(.)
    }
    const double scale = sd / std::sqrt(power);
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      double v = 0;
      for (int k = 0; k < k_count; ++k) v += amp[k] * std::sin(2 * M_PI * freq[k] * t(i) + phase[k]);
      x(i, a) += scale * v;
    }
  }
}

struct PlannedDropout {
  DropoutKind kind;
  Eigen::Index first;  // the first sample concerned, in the uniform (nominal) sampling
  int samples;
  Vector3d offset;  // Spike's
};

// The dropouts of one demonstration, placed in its moving part (moving[i]), none touching another.
std::vector<PlannedDropout> plan_dropouts(const KinestheticGenerator& g, const std::vector<char>& moving, size_t d,
                                          std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> length(g.dropout_samples[0], g.dropout_samples[1]);
  constexpr DropoutKind kKinds[4] = {DropoutKind::Gap, DropoutKind::Skip, DropoutKind::Hold, DropoutKind::Spike};
  const auto n = static_cast<Eigen::Index>(moving.size());
  std::vector<char> taken(moving.size(), 0);  // a dropout's samples and one on either side
  std::vector<PlannedDropout> out;
  for (int k = 0; k < g.dropouts; ++k) {
    // Every variate is drawn whatever the kind: the kind alone changes nothing else.
    const double u_kind = uniform(rng);
    const int len = length(rng);
    Vector3d dir;
    for (int a = 0; a < 3; ++a) dir(a) = normal(rng);
    const double size = g.spike_offset[0] + (g.spike_offset[1] - g.spike_offset[0]) * uniform(rng);
    const double u_where = uniform(rng);
    const DropoutKind kind =
        g.dropout_kind == DropoutKind::Mixed ? kKinds[std::min(3, static_cast<int>(u_kind * 4))] : g.dropout_kind;
    std::vector<Eigen::Index> fits;  // first samples where it fits: all moving, one clear sample on either side
    for (Eigen::Index i = 1; i + len < n; ++i) {
      bool ok = true;
      for (Eigen::Index j = i; ok && j < i + len; ++j) ok = moving[static_cast<size_t>(j)] != 0;
      for (Eigen::Index j = i - 1; ok && j <= i + len; ++j) ok = taken[static_cast<size_t>(j)] == 0;
      if (ok) fits.push_back(i);
    }
    if (fits.empty())
      throw InvalidArgument(cat("demonstration generator: path ", d + 1, " has no room in its moving part for dropout ",
                                k + 1, " of ", len, " samples (fewer or shorter dropouts?)"));
    const Eigen::Index first =
        fits[std::min(fits.size() - 1, static_cast<size_t>(u_where * static_cast<double>(fits.size())))];
    for (Eigen::Index j = first - 1; j <= first + len; ++j) taken[static_cast<size_t>(j)] = 1;
    const double norm = dir.norm();
    out.push_back({kind, first, len, size * (norm > 0 ? Vector3d(dir / norm) : Vector3d::UnitX())});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

}  // namespace

const char* to_string(DropoutKind kind) noexcept {
  switch (kind) {
    case DropoutKind::Gap:
      return "gap";
    case DropoutKind::Skip:
      return "skip";
    case DropoutKind::Hold:
      return "hold";
    case DropoutKind::Spike:
      return "spike";
    case DropoutKind::Mixed:
      return "mixed";
  }
  return "?";
}

DropoutKind dropout_kind_from_string(std::string_view name) {
  for (const DropoutKind k :
       {DropoutKind::Gap, DropoutKind::Skip, DropoutKind::Hold, DropoutKind::Spike, DropoutKind::Mixed})
    if (name == to_string(k)) return k;
  throw InvalidArgument(
      cat("dropout kind '", std::string(name.substr(0, 40)), "' is not one of gap, skip, hold, spike, mixed"));
}

Demonstrations generate_demonstrations(const KinestheticGenerator& g, unsigned seed,
                                       const std::vector<std::string>& names) {
  return generate_recording(g, seed, names).demos;
}

GeneratedRecording generate_recording(const KinestheticGenerator& g, unsigned seed,
                                      const std::vector<std::string>& names) {
  if (names.size() != 3) throw InvalidArgument("demonstration generator: three axis names are needed");
  if (g.paths.empty()) throw InvalidArgument("demonstration generator: no paths");
  if (!(g.rate > 0 && g.speed > 0 && g.ramp >= 0 && g.noise >= 0 && g.via_jitter.minCoeff() >= 0 &&
        g.tremble_duration > 0 && g.hold >= 0 && g.speed_variation >= 0 && g.speed_variation <= 0.7))
    throw InvalidArgument(
        "demonstration generator: rate, speed, tremble_duration > 0; ramp, noise, via_jitter, hold >= 0; "
        "speed_variation in [0, 0.7]");
  if (!(g.tremor >= 0 && std::isfinite(g.tremor) && g.timestamp_jitter >= 0 && std::isfinite(g.timestamp_jitter) &&
        g.dropouts >= 0 && g.dropouts <= 10000 && g.dropout_samples[0] >= 1 &&
        g.dropout_samples[1] >= g.dropout_samples[0] && g.dropout_samples[1] <= 1000000 && g.spike_offset[0] >= 0 &&
        g.spike_offset[1] >= g.spike_offset[0] && std::isfinite(g.spike_offset[1]) && g.length_scale > 0 &&
        std::isfinite(g.length_scale) && g.dropout_kind >= DropoutKind::Gap && g.dropout_kind <= DropoutKind::Mixed))
    throw InvalidArgument(
        "demonstration generator: tremor, timestamp_jitter >= 0; dropouts from 0 to 10000; dropout_samples "
        "[min, max] with 1 <= min <= max <= 1e6; spike_offset [min, max] with 0 <= min <= max; length_scale > 0; "
        "all finite");
  GeneratedRecording rec;
  Demonstrations& out = rec.demos;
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

    // The clean recording: the true times, the positions with sensor noise.
    const auto n = static_cast<Eigen::Index>(samples.size());
    const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) * dt);
    Eigen::MatrixXd x(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      Vector3d p = samples[static_cast<size_t>(i)];
      if (i + 1 < n) p += g.noise * Vector3d(normal(rng), normal(rng), normal(rng));  // the last sample: the target
      x.row(i) = p.transpose();
    }

    // The artefacts of a real recording, each from its own stream.
    if (g.tremor > 0) {
      auto r = artefact_stream(seed, d, kTremor);
      add_tremor(x, grid, g.tremor, r);
    }
    std::vector<PlannedDropout> dropouts;
    if (g.dropouts > 0) {
      // The moving part: samples of the path (not the re-aims, not the hold) at >= 25% of its peak speed.
      std::vector<char> moving(static_cast<size_t>(n), 0);
      double peak = 0;
      for (int i = 1; i <= steps; ++i)
        peak = std::max(peak, cum[static_cast<size_t>(i)] - cum[static_cast<size_t>(i) - 1]);
      for (int i = 1; i < steps; ++i)
        moving[static_cast<size_t>(i)] = cum[static_cast<size_t>(i)] - cum[static_cast<size_t>(i) - 1] >= 0.25 * peak;
      auto r = artefact_stream(seed, d, kDropouts);
      dropouts = plan_dropouts(g, moving, d, r);
    }
    std::vector<char> missing(static_cast<size_t>(n), 0), renumbered(static_cast<size_t>(n), 0);
    for (const auto& p : dropouts)
      for (Eigen::Index i = p.first; i < p.first + p.samples; ++i) {
        if (p.kind == DropoutKind::Hold) x.row(i) = x.row(p.first - 1);
        if (p.kind == DropoutKind::Spike) x.row(i) += p.offset.transpose();
        missing[static_cast<size_t>(i)] = p.kind == DropoutKind::Gap || p.kind == DropoutKind::Skip;
        renumbered[static_cast<size_t>(i)] = p.kind == DropoutKind::Skip;
      }
    std::vector<double> stamp_error;
    if (g.timestamp_jitter > 0) {
      auto r = artefact_stream(seed, d, kJitter);
      std::normal_distribution<double> jitter(0.0, g.timestamp_jitter);
      stamp_error.resize(static_cast<size_t>(n));
      for (auto& e : stamp_error) e = jitter(r);
    }

    // What is written: the samples kept, stamped at their true time (renumbered past a skip) plus the
    // stamp's error, each stamp >= 0.2 nominal periods after the one before.
    Demonstration demo;
    demo.id = static_cast<int>(d + 1);
    std::vector<Eigen::Index> written(static_cast<size_t>(n), -1);  // nominal sample -> written row
    Eigen::Index m = 0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!missing[static_cast<size_t>(i)]) written[static_cast<size_t>(i)] = m++;
    demo.t.resize(m);
    demo.x.resize(m, 3);
    Eigen::Index skipped = 0, last_slot = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (missing[static_cast<size_t>(i)]) {
        skipped += renumbered[static_cast<size_t>(i)];
        continue;
      }
      const Eigen::Index j = written[static_cast<size_t>(i)], slot = i - skipped;
      double t = grid(slot);
      if (!stamp_error.empty() && j > 0)
        t = std::max(t + stamp_error[static_cast<size_t>(i)],
                     demo.t(j - 1) + 0.2 * dt * static_cast<double>(slot - last_slot));
      demo.t(j) = t;
      demo.x.row(j) = x.row(i);
      last_slot = slot;
    }
    if (g.length_scale != 1.0) demo.x *= g.length_scale;
    out.demos.push_back(std::move(demo));

    std::vector<GeneratedDropout> made;
    for (const auto& p : dropouts) {
      const bool removed = p.kind == DropoutKind::Gap || p.kind == DropoutKind::Skip;
      made.push_back({p.kind, written[static_cast<size_t>(removed ? p.first + p.samples : p.first)], p.samples});
    }
    rec.dropouts.push_back(std::move(made));
  }
  return rec;
}

}  // namespace lspbd
