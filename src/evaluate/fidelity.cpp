#include "lspbd/evaluate/fidelity.hpp"

#include <cmath>
#include <limits>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/evaluate/similarity.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd {
using detail::cat;

double FidelityScore::ratio() const noexcept {
  if (demos.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (const auto& d : demos) sum += d.sibling > 0 ? d.distance / d.sibling : std::numeric_limits<double>::infinity();
  return sum / static_cast<double>(demos.size());
}

double FidelityScore::distance() const noexcept {
  if (demos.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (const auto& d : demos) sum += d.distance;
  return sum / static_cast<double>(demos.size());
}

bool FidelityScore::all_converged() const noexcept {
  for (const auto& d : demos)
    if (!d.converged) return false;
  return true;
}

std::vector<double> sibling_distances(const Demonstrations& demos, int threads) {
  demos.validate();
  const int L = static_cast<int>(demos.demos.size());
  std::vector<double> out(static_cast<size_t>(L), 0.0);
  parallel_for(L, threads, [&](int k) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < L; ++j)
      if (j != k)
        best = std::min(best, mean_closest_point_distance(demos.demos[static_cast<size_t>(k)].x,
                                                          demos.demos[static_cast<size_t>(j)].x));
    out[static_cast<size_t>(k)] = std::isfinite(best) ? best : 0.0;
  });
  return out;
}

namespace {

std::vector<double> siblings_of(const Demonstrations& demos, const FidelityOptions& o) {
  if (o.siblings.empty()) return sibling_distances(demos, o.threads);
  if (o.siblings.size() != demos.demos.size())
    throw InvalidArgument(
        cat("fidelity: ", o.siblings.size(), " sibling distances given for ", demos.demos.size(), " demonstrations"));
  return o.siblings;
}

ReproductionOptions with_field(const MotionModel& model, ReproductionOptions o) {
  if (o.velocity_field.radius == 0) o.velocity_field.radius = suggested_field_radius(model);
  return o;
}

DemoFidelity follow(const MotionModel& model, const Demonstration& demo, const ReproductionOptions& o) {
  const Reproduction run = reproduce(model, demo.x.row(0).transpose(), o);
  DemoFidelity f;
  f.distance = mean_closest_point_distance(run.trajectory.x, demo.x);
  f.converged = run.status == Status::Converged;
  return f;
}

}  // namespace

FidelityScore reproduction_fidelity(const MotionModel& model, const Demonstrations& demos, const FidelityOptions& o) {
  demos.validate();
  if (demos.dim() != model.dim())
    throw InvalidArgument(
        cat("fidelity: the demonstrations have ", demos.dim(), " dimensions, the model ", model.dim()));
  const std::vector<double> sibling = siblings_of(demos, o);
  const ReproductionOptions ro = with_field(model, o.reproduction);
  FidelityScore score;
  score.demos.resize(demos.demos.size());
  parallel_for(static_cast<int>(demos.demos.size()), o.threads, [&](int k) {
    const auto i = static_cast<size_t>(k);
    score.demos[i] = follow(model, demos.demos[i], ro);
    score.demos[i].demo = k;
    score.demos[i].sibling = sibling[i];
  });
  return score;
}

FidelityScore lodo_fidelity(const DemoLearner& learn, const Demonstrations& demos, const FidelityOptions& o) {
  demos.validate();
  const int L = static_cast<int>(demos.demos.size());
  if (L < 2) throw InvalidArgument("fidelity: leave-one-demonstration-out needs 2 demonstrations");
  const std::vector<double> sibling = siblings_of(demos, o);
  // The demonstrations left out: every one, or max_folds of them spread evenly (first and last included).
  std::vector<int> out;
  const int folds = o.max_folds > 0 ? std::min(o.max_folds, L) : L;
  for (int f = 0; f < folds; ++f) {
    const int k = folds == 1 ? 0 : static_cast<int>(std::lround(f * (L - 1) / static_cast<double>(folds - 1)));
    if (out.empty() || out.back() != k) out.push_back(k);
  }
  FidelityScore score;
  score.demos.resize(out.size());
  parallel_for(static_cast<int>(out.size()), o.threads, [&](int f) {
    const auto i = static_cast<size_t>(out[static_cast<size_t>(f)]);
    Demonstrations rest;
    rest.names = demos.names;
    rest.unit = demos.unit;
    rest.recorded_pace = demos.recorded_pace;
    for (size_t j = 0; j < demos.demos.size(); ++j)
      if (j != i) rest.demos.push_back(demos.demos[j]);
    const std::unique_ptr<MotionModel> model = learn(rest);
    DemoFidelity& d = score.demos[static_cast<size_t>(f)];
    d = follow(*model, demos.demos[i], with_field(*model, o.reproduction));
    d.demo = static_cast<int>(i);
    d.sibling = sibling[i];
  });
  return score;
}

}  // namespace lspbd
