// The LASA benchmark's methods: registry kinds (motion/registry.hpp) with the benchmark's stated rules --
// sigma and C by leave-one-demonstration-out over the benchmark's grid, the velocity field at the goal
// (`<kind>-vf` adds it), and the reuse of fits between methods of one shape.
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "benchmark/detail/lasa_grid.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/motion/stable_ds2.hpp"

namespace lspbd {
using detail::cat;

namespace {

// The names of before the registry, kept as aliases (results are identical for the same method).
const std::vector<std::pair<std::string, std::string>>& aliases() {
  static const std::vector<std::pair<std::string, std::string>> a = {{"lssvm-ds1", "ds1"},
                                                                     {"lssvm-ds1-vf", "ds1-vf"},
                                                                     {"lssvm-ds2", "ds2"},
                                                                     {"lssvm-prior", "prior-ds1"},
                                                                     {"lssvm-clf", "stable-ds1"}};
  return a;
}

// The field by default, except for the plain formalisms the benchmark reports as published (ds1,
// position) and GMR as is; a new kind gets the field.
bool field_by_default(const std::string& kind) { return kind != "ds1" && kind != "position" && kind != "gmr"; }

// A kind built around another's whole model: stable-ds2 around stable-ds1 (learn_model("stable-ds2") learns
// that stable-ds1 with the same settings first; the benchmark's rules give both the same).
const char* wraps_model_of(const std::string& kind) { return kind == "stable-ds2" ? "stable-ds1" : nullptr; }

// A kind whose residual's grid search is another's: only what it adds (the CLF) is new.
const char* reuses_sigma_C_of(const std::string& kind) {
  return kind == "stable-ds1" || kind == "stable-ds2" ? "prior-ds1" : nullptr;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

const std::vector<std::string>& lasa_methods() {
  static const std::vector<std::string> m = {"ds1", "ds1-vf", "ds2", "prior-ds1", "stable-ds1", "stable-ds2", "gmr"};
  return m;
}

LasaMethod lasa_method(const std::string& name) {
  std::string n = name;
  for (const auto& [old_name, new_name] : aliases())
    if (n == old_name) n = new_name;
  const bool vf = n.size() > 3 && n.compare(n.size() - 3, 3, "-vf") == 0;
  const std::string kind = vf ? n.substr(0, n.size() - 3) : n;
  for (const auto& k : model_kinds())
    if (k.name == kind) return {name, kind, vf || field_by_default(kind)};
  std::string old;
  for (const auto& a : aliases()) old += (old.empty() ? "" : ", ") + a.first;
  throw InvalidArgument(cat("LASA: method '", name, "' is not one of ", model_kind_names(),
                            " (each also as <name>-vf, with the velocity field), or the older ", old));
}

void detail::train_lasa_method(MethodResult& m, const LasaShape& s, const LasaOptions& o,
                               const std::vector<MethodResult>& done) {
  const auto t0 = Clock::now();
  const LasaMethod method = lasa_method(m.method);
  const double R = o.field_radius_share * s.start_distance;
  const MethodResult* same = nullptr;
  const MethodResult* base = nullptr;
  const MethodResult* inner = nullptr;
  for (const auto& d : done) {
    const std::string kind = lasa_method(d.method).kind;
    if (kind == method.kind && !same) same = &d;
    if (const char* b = reuses_sigma_C_of(method.kind); b && kind == b && !base) base = &d;
    if (const char* w = wraps_model_of(method.kind); w && kind == w && !inner) inner = &d;
  }
  if (same) {  // the same kind trained by the same rules: the same model (ds1-vf after ds1)
    m.model = motion_model_from_json(same->model->to_json(), cat("LASA ", same->method));
    m.settings = same->settings;
    m.settings.erase("field_radius");
  } else if (inner) {  // stable-ds2 around the stable-ds1 already trained: the model learn_model would make
    LearnReport report;
    m.model = stable_ds2_around(s.train, motion_model_from_json(inner->model->to_json(), cat("LASA ", inner->method)),
                                &report);
    m.settings = inner->settings;
    m.settings.erase("field_radius");
    for (const auto& [k, v] : report.chosen) m.settings[k] = v;
  } else {
    LearnSettings ls;
    ls.goal = s.goal;
    ls.threads = o.threads;
    ls.sigma_factors = o.sigma_factors;
    ls.Cs = o.Cs;
    ls.floor_radius = R;
    ls.max_components = o.gmr_max_components;
    if (base) {
      ls.sigma = base->settings.at("sigma");
      ls.C = base->settings.at("C");
    }
    LearnReport report;
    m.model = learn_model(method.kind, s.train, ls, &report);
    m.settings.clear();
    for (const auto& [k, v] : report.chosen) m.settings[k] = v;
    if (base) m.settings["lodo_rms"] = base->settings.at("lodo_rms");
  }
  m.field.radius = method.field ? R : 0.0;
  if (method.field) m.settings["field_radius"] = R;
  m.train_seconds = seconds_since(t0);
}

}  // namespace lspbd
