#include "lspbd/motion/registry.hpp"

#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "motion/detail/kinds.hpp"

namespace lspbd {
using detail::cat;

const std::vector<ModelKind>& model_kinds() {
  // The registration list: adding a model is its source file (with its kind) and one line here.
  static const std::vector<ModelKind> kinds = [] {
    std::vector<ModelKind> k = detail::lssvm_kinds();
    for (auto& s : detail::stable_ds_kinds()) k.push_back(std::move(s));
    k.push_back(detail::gmr_kind());
    k.push_back(detail::stable_ds2_kind());
    for (auto& kind : k)  // a kind's learn writes its report; callers may pass none
      kind.learn = [inner = std::move(kind.learn)](const Demonstrations& d, const LearnSettings& s, LearnReport* r) {
        LearnReport ignored;
        return inner(d, s, r ? r : &ignored);
      };
    return k;
  }();
  return kinds;
}

std::string model_kind_names() {
  std::string all;
  for (const auto& k : model_kinds()) all += (all.empty() ? "" : ", ") + k.name;
  return all;
}

const ModelKind& model_kind(const std::string& name) {
  for (const auto& k : model_kinds())
    if (k.name == name) return k;
  throw InvalidArgument(cat("model kind '", name, "' is not one of ", model_kind_names()));
}

const char* order_name(ModelType type) noexcept {
  switch (type) {
    case ModelType::PositionRecursion:
      return "position";
    case ModelType::FirstOrderDs:
      return "first order";
    case ModelType::SecondOrderDs:
      return "second order";
  }
  return "?";
}

std::unique_ptr<MotionModel> learn_model(const std::string& kind, const Demonstrations& demos,
                                         const LearnSettings& settings, LearnReport* report) {
  return model_kind(kind).learn(demos, settings, report);
}

namespace detail {

void require_sigma_and_C_together(const LearnSettings& s, const std::string& kind) {
  if (s.sigma.has_value() != s.C.has_value())
    throw InvalidArgument(cat(kind, ": give both --sigma and --C, or neither (then the kind's rule chooses them)"));
}

void reject_approx(const LearnSettings& s, const std::string& kind) {
  if (s.approx) throw InvalidArgument(cat(kind, " has no Nystrom approximation; leave --approx out (or use ds1)"));
}

const ModelKind& kind_of_file(const nlohmann::json& m, ModelType type, const std::string& learner,
                              const std::string& where) {
  if (m.contains("kind")) {
    const std::string name = get_string(m, "kind", where);
    const ModelKind* kind = nullptr;
    for (const auto& k : model_kinds())
      if (k.name == name) kind = &k;
    if (!kind) throw InputError(cat(where, ": kind '", name, "' is not known (known: ", model_kind_names(), ")"));
    if (kind->learner != learner || kind->type != type)
      throw InputError(cat(where, ": a ", name, " model has learner '", kind->learner, "' and model_type '",
                           to_string(kind->type), "', the file says '", learner, "' and '", to_string(type), "'"));
    return *kind;
  }
  // Files written before the "kind" key: the learner and the formalism name the kind.
  std::string learners, types;
  for (const auto& k : model_kinds()) {
    if (k.learner == learner) {
      if (k.type == type) return k;
      if (types.find(to_string(k.type)) == std::string::npos)
        types += (types.empty() ? "" : " or ") + std::string(to_string(k.type));
    }
    if ((", " + learners + ", ").find(", " + k.learner + ", ") == std::string::npos)
      learners += (learners.empty() ? "" : ", ") + k.learner;
  }
  if (!types.empty()) throw InputError(cat(where, ": a ", learner, " model must be of type ", types));
  throw InputError(cat(where, ": learner '", learner, "' is not known (expected ", learners, ")"));
}

}  // namespace detail
}  // namespace lspbd
