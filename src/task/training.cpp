#include "lspbd/task/training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/learn/clf.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "lspbd/reproduce/options.hpp"

namespace lspbd {
using detail::cat;

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Velocities from central differences over `half` samples on each side (one-sided at the ends), at the recorded
// rate: the backward difference the paper uses assigns to x_i the mean velocity of the period before it, half a
// training period late, and a field learnt from it turns late at every corner (at 17 Hz, 30 ms: the via points
// cut or overshot by centimetres). Training at a lower rate then keeps these velocities (downsample keeps them).
Demonstrations with_central_velocities(Demonstrations demos, int half) {
  for (auto& d : demos.demos) {
    const Eigen::Index n = d.samples();
    d.xdot.resize(n, d.x.cols());
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index lo = std::max<Eigen::Index>(0, i - half), hi = std::min<Eigen::Index>(n - 1, i + half);
      d.xdot.row(i) = (d.x.row(hi) - d.x.row(lo)) / (d.t(hi) - d.t(lo));
    }
    d.xddot.resize(0, 0);  // differenced from these velocities where a formalism needs it
  }
  return demos;
}

Demonstrations downsampled_with_velocities(const Demonstrations& demos, double rate) {
  if (rate <= 0) return demos;
  const int factor = std::max(1, static_cast<int>(std::lround(1.0 / (demos.mean_sampling_period() * rate))));
  Demonstrations out = demos;
  for (auto& d : out.demos) d = downsample(d, factor);
  return out;
}

std::optional<double> chosen(const LearnReport& r, const char* key) {
  for (const auto& [k, v] : r.chosen)
    if (k == key) return v;
  return std::nullopt;
}

// Step 4c: the candidate (sigma, C) whose held-out reproductions follow their demonstrations best. Returns the
// index of the best candidate and its score; `scores` gets every candidate's.
struct FidelityChoice {
  double sigma = 0, C = 0;
  std::optional<double> rate;
  FidelityScore score;
  double ratio = 0;  // +inf when a held-out reproduction did not converge
};

std::vector<FidelityChoice> rank_for_fidelity(const ModelKind& kind, const Demonstrations& demos,
                                              const LearnSettings& s, double sigma, double C,
                                              const FidelitySelection& f, const ReproductionOptions& reproduction,
                                              bool user_rate) {
  FidelityOptions fo;
  fo.reproduction = reproduction;
  // A held-out reproduction that has not converged in three times the longest demonstration counts as not
  // converging (the candidate ranks last either way): it need not run to the default time limit.
  if (!fo.reproduction.t_max) fo.reproduction.t_max = 3.0 * demos.longest_duration();
  fo.threads = s.threads;
  fo.max_folds = f.max_folds;
  fo.siblings = sibling_distances(demos, s.threads);  // the same for every candidate
  std::vector<FidelityChoice> out;
  // Each fold learns from every k-th sample when the demonstrations hold more than kFoldSamples, with C x k
  // (eq. 3's data term sums over samples: the screen's rule, docs/design.md "Model selection"): the ranking of
  // candidates, not the final fit, is what the folds decide.
  constexpr double kFoldSamples = 600;
  double samples = 0;
  for (const auto& d : demos.demos) samples += static_cast<double>(d.samples());
  const int k = std::max(1, static_cast<int>(std::ceil(samples / kFoldSamples)));
  std::vector<std::tuple<double, double, double>> seen;
  for (const FidelityCandidate& cand : f.candidates) {
    const double fs = cand.sigma, fc = cand.C;
    LearnSettings c = s;
    if (!user_rate) c.convergence_rate_factor = cand.rate;
    const std::tuple<double, double, double> key{fs, fc, c.convergence_rate_factor.value_or(1.0)};
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;  // the user's rate: fewer candidates
    seen.push_back(key);
    c.stride = s.stride * k;
    c.sigma = sigma * fs;
    c.C = C * fc * k;
    c.sigma_factors.clear();
    c.Cs.clear();
    c.threads = 1;  // the folds run in parallel
    FidelityScore score;
    try {
      score = lodo_fidelity([&](const Demonstrations& rest) { return kind.learn(rest, c, nullptr); }, demos, fo);
    } catch (const NumericalError&) {
      continue;  // a candidate that cannot be fitted is no candidate
    }
    // A candidate whose held-out reproductions do not all converge is worse than any that do.
    const double ratio = score.all_converged() ? score.ratio() : std::numeric_limits<double>::infinity();
    FidelityChoice choice;
    choice.sigma = *c.sigma;
    choice.C = C * fc;
    choice.rate = c.convergence_rate_factor;
    choice.ratio = ratio;
    choice.score = std::move(score);
    out.push_back(std::move(choice));
  }
  // Best first; ties (and candidates that do not converge) keep their order, the first being step 4's choice.
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.ratio < b.ratio; });
  return out;
}

// A quick check of a candidate model: every demo's start and two starts on its ring converge within three times the
// longest demonstration (a model that converges only slowly is no better choice than step 4's).
bool converges_quickly(const MotionModel& model, const Demonstrations& demos, const ConvergenceCheckOptions& base,
                       int threads) {
  ConvergenceCheckOptions c = base;
  c.ring_points = 2;
  c.threads = threads;
  if (c.reproduction.velocity_field.radius == 0) c.reproduction.velocity_field.radius = suggested_field_radius(model);
  c.reproduction.t_max = 3.0 * demos.longest_duration();
  return check_convergence(model, demos, c).failed() == 0;
}
// Step 4c (FidelitySelection): ranks the candidates by held-out fidelity, keeps the best whose model converges
// quickly, and says so in r's lines.
void select_for_fidelity(const ModelKind& kind, const Demonstrations& demos, const Demonstrations& recorded,
                         const LearnSettings& s, const TrainingOptions& o, double sigma_in, double C_in,
                         const std::string& unit, TrainingResult& r, LearnSettings& kept) {
  const std::optional<double> sigma = sigma_in, C = C_in;
  ReproductionOptions ro = o.checking.reproduction;
  // The folds vary the residual: they keep the CLF the whole recording gave (its fit is most of a learn's time).
  LearnSettings folds = s;
  if (const Wsaqf* V = r.model->lyapunov_function()) folds.clf = *V;
  const bool user_rate = o.learn.convergence_rate_factor.has_value() || !kind.stable;
  const std::vector<FidelityChoice> ranked =
      rank_for_fidelity(kind, demos, folds, *sigma, *C, o.fidelity, ro, user_rate);
  // The best-ranked candidate whose model also converges quickly from the rings; at most two tried beside
  // step 4's own model, which stands otherwise.
  const FidelityChoice* f = nullptr;
  int refits = 0;
  for (const FidelityChoice& c : ranked) {
    if (!std::isfinite(c.ratio)) break;
    const bool same = c.sigma == *sigma && c.C == *C && c.rate == s.convergence_rate_factor;
    if (same) {
      f = &c;
      break;
    }
    if (refits++ == 2) break;
    LearnSettings fixed = folds;  // the recording's CLF: it depends on the data only, not on sigma, C or rate
    fixed.convergence_rate_factor = c.rate;
    fixed.sigma = c.sigma;
    fixed.C = c.C;
    fixed.sigma_factors.clear();
    fixed.Cs.clear();
    LearnReport report;
    auto model = kind.learn(demos, fixed, &report);
    if (!converges_quickly(*model, recorded, o.checking, s.threads)) continue;
    r.model = std::move(model);
    // The CLF was given, not fitted again: its terms and violated share are the recording's fit's.
    for (auto& [key, value] : report.chosen)
      if (const auto first = chosen(r.learning, key.c_str()); first && key.rfind("clf_", 0) == 0) value = *first;
    std::erase_if(report.chosen, [](const auto& kv) { return kv.first == "sigma" || kv.first == "C"; });
    report.chosen.insert(report.chosen.begin(), {{"sigma", c.sigma}, {"C", c.C}});
    if (c.rate) report.chosen.emplace_back("convergence_rate", *c.rate);
    report.chosen.insert(report.chosen.end(), {{"velocity_lodo_sigma", *sigma}, {"velocity_lodo_C", *C}});
    r.learning = std::move(report);
    kept = fixed;
    f = &c;
    break;
  }
  if (!f) {  // step 4's model stands: its own held-out figure
    for (const FidelityChoice& c : ranked)
      if (c.sigma == *sigma && c.C == *C && c.rate == s.convergence_rate_factor) f = &c;
  }
  if (!f && !ranked.empty()) f = &ranked.front();
  if (f) {
    r.lines.push_back(cat("held-out fidelity (", f->score.demos.size(), " demos, each followed by a model learnt ",
                          "without it): ", detail::short_number(f->score.distance()), " ", unit,
                          " from it on average, ", detail::short_number(f->score.ratio()),
                          " x its distance to the nearest other demo; of ", ranked.size(), " (sigma, C, rate) tried"));
    r.fidelity = f->score;
  }
}

// A stable first-order kind whose check found starts that do not converge: its CLF may have a minimum of its
// own on the crease of a steep asymmetric term (V's gradient there normal to the term's wall, so that no step
// goes down V; seen with a term 1e9 times steeper than P0 centred 60 reaches away). Refitted with the terms
// bounded (centre within 3 reaches, steepness within 1e3 x P0's) at the same sigma, C and rate, the model
// replaces r's when more starts converge, and r's lines say so.
void retry_with_bounded_clf(const ModelKind& kind, const Demonstrations& demos, const Demonstrations& recorded,
                            const LearnSettings& kept, const ConvergenceCheckOptions& check, TrainingResult& r) {
  if (kind.type != ModelType::FirstOrderDs || !r.model->lyapunov_function()) return;
  Eigen::Index rows = 0;
  for (const auto& d : demos.demos) rows += d.samples();
  const Eigen::Index dim = demos.dim();
  if (rows == 0 || demos.demos.front().xdot.size() == 0) return;
  Eigen::MatrixXd X(rows, dim), Xdot(rows, dim);
  Eigen::Index at = 0;
  const Eigen::VectorXd goal = r.model->goal();
  for (const auto& d : demos.demos) {
    X.middleRows(at, d.samples()) = d.x.rowwise() - goal.transpose();
    Xdot.middleRows(at, d.samples()) = d.xdot;
    at += d.samples();
  }
  ClfFitOptions bounded;
  bounded.max_centre = 3;
  bounded.max_steepness = 1e3;
  bounded.threads = kept.threads;
  LearnSettings refit = kept;
  LearnReport report;
  std::unique_ptr<MotionModel> model;
  ClfFit fit;
  try {
    fit = fit_clf(X, Xdot, bounded);
    refit.clf = fit.clf;
    model = kind.learn(demos, refit, &report);
  } catch (const Error&) {
    return;  // no bounded fit: the first model stands
  }
  ConvergenceCheck second = check_convergence(*model, recorded, check);
  const int before = r.check->failed(), after = second.failed();
  if (after >= before) {
    r.lines.push_back(cat("the CLF refitted with bounded terms converged from no more starts (", after,
                          " fail): the first fit stands"));
    return;
  }
  r.lines.push_back(cat("the CLF refitted with bounded terms (centres within 3 reaches, steepness within 1e3): ",
                        second.starts.size() - static_cast<size_t>(after), " of ", second.starts.size(),
                        " starts converge (", before, " did not with the first fit)"));
  r.model = std::move(model);
  for (auto& [key, value] : report.chosen)
    if (key == "clf_violated_share") value = fit.violated_share;  // the CLF was given: its fit's share
  for (const auto& kv : r.learning.chosen)  // what else the first fit chose (the selection's figures, the rate)
    if (!chosen(report, kv.first.c_str())) report.chosen.push_back(kv);
  r.learning = std::move(report);
  r.check = std::move(second);
}

}  // namespace

TrainingResult train_from_recording(const Demonstrations& recorded, const TrainingOptions& o) {
  const ModelKind& kind = model_kind(o.kind);
  recorded.validate();
  TrainingResult r;
  auto t0 = std::chrono::steady_clock::now();
  // Smoothing works at the recorded rate (more samples per window), before any downsampling.
  PreprocessOptions pre = o.preprocessing;
  if (o.learn.goal && !pre.goal) pre.goal = o.learn.goal;
  if (!o.preprocess) pre.repair = pre.smooth = pre.trim = pre.align_goal = false;
  Demonstrations demos = preprocess(recorded, pre, &r.preprocessing);
  for (auto& line : r.preprocessing.lines(recorded.names)) r.lines.push_back(line);
  const double recorded_rate = 1.0 / recorded.mean_sampling_period();
  if (o.training_rate && !(*o.training_rate >= 0 && std::isfinite(*o.training_rate)))
    throw InvalidArgument(cat("training rate must be a finite number >= 0 Hz, got ", *o.training_rate));
  const RecordedPace pace_as_recorded = measure_pace(demos);  // at the recorded rate, before downsampling
  const double rate = o.training_rate ? *o.training_rate : suggest_training_rate(demos);
  r.rate_by_rule = !o.training_rate;
  const size_t recorded_samples = [&] {
    size_t n = 0;
    for (const auto& d : demos.demos) n += static_cast<size_t>(d.samples());
    return n;
  }();
  if (o.preprocess && o.central_velocities) {
    const double factor = rate > 0 ? 1.0 / (demos.mean_sampling_period() * rate) : 1.0;
    demos = downsampled_with_velocities(
        with_central_velocities(std::move(demos), std::max(1, static_cast<int>(std::lround(factor / 2)))), rate);
  } else {
    demos = at_training_rate(demos, rate);
  }
  size_t kept = 0;
  for (const auto& d : demos.demos) kept += static_cast<size_t>(d.samples());
  // Downsampled: the model keeps the recording's pace and rate (learnt as recorded, its own samples are those).
  if (kept < recorded_samples) demos.recorded_pace = pace_as_recorded;
  r.seconds.emplace_back("preprocess", since(t0));
  r.training_rate = rate > 0 ? 1.0 / demos.mean_sampling_period() : recorded_rate;
  r.lines.push_back(rate > 0 ? cat("training rate ", r.training_rate, " Hz (recorded at ", recorded_rate, " Hz",
                                   r.rate_by_rule ? "; the rule: about 100 samples per demo" : "", ")")
                             : cat("training rate: as recorded, ", recorded_rate, " Hz"));
  LearnSettings s = o.learn;
  if (!s.convergence_rate_factor) s.convergence_rate_factor = 1.0;  // a bounded time to converge (training.hpp)
  if (pre.align_goal && !s.goal) s.goal = r.preprocessing.goal;     // the goal the ends were aligned to
  if (!s.sigma && !s.C && s.sigma_factors.empty()) {  // the one default grid, for every kind that takes one
    s.sigma_factors = default_sigma_factors();
    s.Cs = default_Cs();
  }
  t0 = std::chrono::steady_clock::now();
  r.model = kind.learn(demos, s, &r.learning);
  for (const auto& step : r.learning.seconds) r.seconds.push_back(step);
  r.seconds.emplace_back("learn", since(t0));
  const std::string unit = recorded.unit.empty() ? std::string("units") : recorded.unit;
  const auto sigma = chosen(r.learning, "sigma"), C = chosen(r.learning, "C");
  // The settings that give r.model again (sigma and C fixed at the chosen ones), for a refit below.
  LearnSettings settings = s;
  if (sigma && C) settings.sigma = *sigma, settings.C = *C, settings.sigma_factors.clear(), settings.Cs.clear();
  if (o.fidelity.enabled && !o.learn.sigma && sigma && C && kind.type != ModelType::PositionRecursion &&
      demos.demos.size() >= 3 && !o.fidelity.candidates.empty()) {
    t0 = std::chrono::steady_clock::now();
    select_for_fidelity(kind, demos, recorded, s, o, *sigma, *C, unit, r, settings);
    r.seconds.emplace_back("fidelity", since(t0));
  }
  std::ostringstream chosen;
  for (const auto& [key, value] : r.learning.chosen) chosen << (chosen.tellp() ? ", " : "") << key << " = " << value;
  r.lines.push_back(cat(kind.name, " (", order_name(kind.type), kind.stable ? ", stable" : "", ") from ",
                        demos.demos.size(), " demos", chosen.tellp() ? "; chose " : "", chosen.str()));
  const DemoSummary& pace = r.model->demos();
  r.lines.push_back(cat("demonstrated pace: peak speed ", detail::short_number(pace.peak_speed), " ", unit,
                        "/s, acceleration ", detail::short_number(pace.acceleration_p99), " ", unit,
                        "/s^2 (99th percentile); reach ", detail::short_number(pace.extent), " ", unit,
                        recorded.unit.empty() ? " (unit not stated: --units)" : ""));
  if (o.check) {
    ConvergenceCheckOptions c = o.checking;
    c.threads = c.threads ? c.threads : s.threads;
    // As `lspbd reproduce` runs it by default: with the velocity field at the goal (eq. 9-10).
    if (c.reproduction.velocity_field.radius == 0)
      c.reproduction.velocity_field.radius = suggested_field_radius(*r.model);
    t0 = std::chrono::steady_clock::now();
    r.check = check_convergence(*r.model, recorded, c);
    r.seconds.emplace_back("check", since(t0));
    r.lines.push_back(cat("check: ", r.check->starts.size() - static_cast<size_t>(r.check->failed()), " of ",
                          r.check->starts.size(), " starts (the demos' own and rings around them) converge"));
    if (r.check->failed() > 0) retry_with_bounded_clf(kind, demos, recorded, settings, c, r);
    r.warnings = r.check->warnings();
  }
  r.demos = std::move(demos);
  return r;
}

nlohmann::json training_json(const TrainingResult& r) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j{{"lines", r.lines},
                   {"warnings", r.warnings},
                   {"training_rate", number(r.training_rate)},
                   {"unit", r.model ? r.model->demos().unit : std::string()}};
  if (r.fidelity) {
    nlohmann::json demos = nlohmann::json::array();
    for (const auto& d : r.fidelity->demos)
      demos.push_back({{"demo", d.demo},
                       {"distance", number(d.distance)},
                       {"sibling", number(d.sibling)},
                       {"converged", d.converged}});
    j["fidelity"] = {
        {"ratio", number(r.fidelity->ratio())}, {"distance", number(r.fidelity->distance())}, {"left_out", demos}};
  }
  return j;
}

}  // namespace lspbd
