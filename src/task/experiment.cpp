#include "lspbd/task/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/motion/lssvm_model.hpp"
#include "lspbd/motion/stable_ds2.hpp"

namespace lspbd {
using detail::cat;
using nlohmann::json;

TaskSpace task_space(const Task& task) {
  TaskSpace s;
  s.obstacles = task.obstacles;
  s.boundary = task.boundary;
  s.tool_radius = 0.5 * task.tool_diameter;
  s.speed_limit = task.limits.speed;
  s.acceleration_limit = task.limits.acceleration;
  s.start_window = task.start_window;
  return s;
}

namespace {

// The configuration's model on these demonstrations: its registry kind, or its LS-SVM formalism.
std::unique_ptr<MotionModel> learn_config(const ExperimentConfig& c, const Demonstrations& demos) {
  if (!c.model_kind.empty()) return learn_model(c.model_kind, demos, c.learn);
  return train(demos, c.model);
}

// A configuration's model on one draw: trained once and shared by the configurations that name it in
// `model_of` (read only: queries are thread-safe).
struct DrawModel {
  std::shared_ptr<const MotionModel> model;
  double lodo_rms = 0;
  std::string error;
};

// A numerical failure is the draw's result; with `probe` (draw 0, before the run) any other error is the
// configuration's and propagates.
DrawModel train_draw(const ExperimentConfig& c, const Demonstrations& demos, bool probe = false) {
  DrawModel m;
  try {
    auto model = learn_config(c, demos);
    if (c.model_kind.empty()) {
      const TrainingPairs p = training_pairs(demos, c.model.type, model->goal(), c.model.stride);
      m.lodo_rms = rms(block_residuals(p.X, p.Y, p.block, c.model.lssvm));
    }
    m.model = std::move(model);
  } catch (const NumericalError& e) {
    m.error = e.what();
  } catch (const Error& e) {
    if (probe) throw;
    m.error = e.what();
  }
  return m;
}

// The model of `c` from its owner's on the same draw: the same one, or stable-ds2 built around a stable-ds1.
DrawModel derive_draw(const ExperimentConfig& c, const ExperimentConfig& owner, const DrawModel& from,
                      const Demonstrations& demos) {
  if (!from.model || c.model_kind == owner.model_kind) return from;
  DrawModel m;
  try {
    m.model = stable_ds2_around(demos, motion_model_from_json(from.model->to_json(), "experiment " + owner.name));
  } catch (const Error& e) {
    m.error = e.what();
  }
  return m;
}

DrawResult reproduce_draw(const Task& task, const TaskSpace& space, const ExperimentConfig& c, const DrawModel& m,
                          int draw, bool keep) {
  DrawResult r;
  r.draw = draw;
  if (!m.model) {
    r.error = m.error;
    return r;
  }
  r.trained = true;
  r.lodo_rms = m.lodo_rms;
  r.goal = c.reproduction.goal.value_or(m.model->goal());
  for (const auto& s : task.starts) {
    // Avoiding: among the task's obstacles where they are at each time; else the unguarded motion.
    Reproduction rep = c.reproduction.modulation.enabled ? reproduce_task(task, *m.model, s, c.reproduction)
                                                         : reproduce(*m.model, s, c.reproduction);
    r.starts.push_back(evaluate(rep, space));
    if (keep) r.reproductions.push_back(std::move(rep));
  }
  r.aggregate = aggregate(r.starts);
  return r;
}

// For each configuration, the index of the earlier one whose model it takes (-1: its own: also when that
// one is not in the run, e.g. left out by --configs), checked.
std::vector<int> model_owners(const std::vector<ExperimentConfig>& configs) {
  std::vector<int> owner(configs.size(), -1);
  for (size_t i = 0; i < configs.size(); ++i) {
    const ExperimentConfig& c = configs[i];
    if (c.model_of.empty()) continue;
    for (size_t j = 0; j < i && owner[i] < 0; ++j)
      if (configs[j].name == c.model_of) owner[i] = static_cast<int>(j);
    if (owner[i] < 0) continue;
    const ExperimentConfig& o = configs[static_cast<size_t>(owner[i])];
    if (!o.model_of.empty())
      throw InvalidArgument(cat("experiment: configuration '", c.name, "' takes the model of '", c.model_of,
                                "', which itself takes another's"));
    const bool same = c.model_kind == o.model_kind,
               wraps = c.model_kind == "stable-ds2" && o.model_kind == "stable-ds1";
    if (c.model_kind.empty() || !(same || wraps) || c.training_rate != o.training_rate)
      throw InvalidArgument(cat("experiment: configuration '", c.name, "' cannot take the model of '", c.model_of,
                                "': it needs the same model kind (or stable-ds2 on stable-ds1) and training rate"));
  }
  return owner;
}

}  // namespace

ExperimentResult run_experiment(const Task& task, const std::vector<ExperimentConfig>& configs,
                                const ExperimentOptions& options) {
  if (options.draws < 1) throw InvalidArgument(cat("experiment: draws must be >= 1, got ", options.draws));
  const std::vector<int> owner = model_owners(configs);
  ExperimentResult result;
  const unsigned base = task.demos.generator ? task.demos.generator->seed : 0;
  for (int k = 0; k < options.draws; ++k) {
    result.recorded.push_back(k == 0 ? recorded_demonstrations(task)
                                     : recorded_demonstrations(task, base + static_cast<unsigned>(k)));
    result.demos.push_back(at_training_rate(result.recorded.back(), task.demos.training_rate));
  }
  const int n_configs = static_cast<int>(configs.size()), draws = options.draws;
  auto demos_of = [&](const ExperimentConfig& c, int k) {
    return c.training_rate ? at_training_rate(result.recorded[static_cast<size_t>(k)], *c.training_rate)
                           : result.demos[static_cast<size_t>(k)];
  };
  // models[c][k]: trained once per configuration that owns its model and draw, in parallel.
  std::vector<std::vector<DrawModel>> models(configs.size(), std::vector<DrawModel>(static_cast<size_t>(draws)));
  // Draw 0 first: every reproduction option is checked before the run (a model of draw 0 gives the
  // defaults); the first bad configuration, in their order, is the error.
  std::vector<std::exception_ptr> bad(configs.size());
  parallel_for(n_configs, options.threads, [&](int c) {
    if (owner[static_cast<size_t>(c)] >= 0) return;
    const ExperimentConfig& config = configs[static_cast<size_t>(c)];
    try {
      DrawModel m = train_draw(config, demos_of(config, 0), true);
      if (m.model) (void)resolve(*m.model, config.reproduction);
      models[static_cast<size_t>(c)][0] = std::move(m);
    } catch (...) {
      bad[static_cast<size_t>(c)] = std::current_exception();
    }
  });
  for (int c = 0; c < n_configs; ++c) {
    const int o = owner[static_cast<size_t>(c)];
    if (o < 0 || bad[static_cast<size_t>(o)]) continue;
    const ExperimentConfig& config = configs[static_cast<size_t>(c)];
    try {
      models[static_cast<size_t>(c)][0] =
          derive_draw(config, configs[static_cast<size_t>(o)], models[static_cast<size_t>(o)][0], demos_of(config, 0));
      if (const auto& m = models[static_cast<size_t>(c)][0].model) (void)resolve(*m, config.reproduction);
    } catch (...) {
      bad[static_cast<size_t>(c)] = std::current_exception();
    }
  }
  for (const auto& e : bad)
    if (e) std::rethrow_exception(e);
  parallel_for(n_configs * (draws - 1), options.threads, [&](int job) {
    const int c = job / (draws - 1), k = 1 + job % (draws - 1);
    if (owner[static_cast<size_t>(c)] >= 0) return;
    const ExperimentConfig& config = configs[static_cast<size_t>(c)];
    models[static_cast<size_t>(c)][static_cast<size_t>(k)] = train_draw(config, demos_of(config, k));
  });
  for (int c = 0; c < n_configs; ++c)
    if (const int o = owner[static_cast<size_t>(c)]; o >= 0)
      for (int k = 1; k < draws; ++k)
        models[static_cast<size_t>(c)][static_cast<size_t>(k)] = derive_draw(
            configs[static_cast<size_t>(c)], configs[static_cast<size_t>(o)],
            models[static_cast<size_t>(o)][static_cast<size_t>(k)], demos_of(configs[static_cast<size_t>(c)], k));
  for (const auto& c : configs) result.configs.push_back({c, std::vector<DrawResult>(static_cast<size_t>(draws))});
  const TaskSpace space = task_space(task);
  const int total = n_configs * draws;
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  parallel_for(total, options.threads, [&](int job) {
    const int c = job / draws, k = job % draws;
    result.configs[static_cast<size_t>(c)].draws[static_cast<size_t>(k)] = reproduce_draw(
        task, space, configs[static_cast<size_t>(c)], models[static_cast<size_t>(c)][static_cast<size_t>(k)], k,
        options.keep_every_draw || (k == 0 && options.keep_draw0));
    const int d = ++done;
    if (options.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      options.progress(d, total);
    }
  });
  result.trends = paper_trends(result.configs);
  return result;
}

std::vector<TrendResult> paper_trends(const std::vector<ConfigResult>& configs) {
  std::map<std::string, const ConfigResult*> by;
  for (const auto& c : configs) by[c.config.name] = &c;
  struct Claim {
    std::string text;
    std::vector<const char*> needs;
    std::function<bool(int)> holds;
  };
  auto con = [&](const char* n, int k) { return by[n]->draws[static_cast<size_t>(k)].aggregate.convergence_rate; };
  auto suc = [&](const char* n, int k) { return by[n]->draws[static_cast<size_t>(k)].aggregate.success_rate; };
  auto acc = [&](const char* n, int k) { return by[n]->draws[static_cast<size_t>(k)].aggregate.max_acceleration; };
  const std::vector<Claim> claims = {
      {"the DS succeeds more often than the position recursion (94% vs 20%)",
       {"ds2", "position"},
       [&](int k) { return suc("ds2", k) > suc("position", k); }},
      {"the DS converges more often than the position recursion (position: 22%)",
       {"ds2", "position"},
       [&](int k) { return con("ds2", k) > con("position", k); }},
      {"the position recursion accelerates harder than the DS (500 mm/s^2 peaks)",
       {"ds2", "position"},
       [&](int k) { return acc("position", k) > acc("ds2", k); }},
      {"sigma = 300 succeeds more often than 210 and 1166 (94% vs 26%, 8%)",
       {"ds2", "ds2-sigma210", "ds2-sigma1166"},
       [&](int k) { return suc("ds2", k) > std::max(suc("ds2-sigma210", k), suc("ds2-sigma1166", k)); }},
      {"a larger sigma converges more often (90% <= 94% <= 100%)",
       {"ds2", "ds2-sigma210", "ds2-sigma1166"},
       [&](int k) { return con("ds2-sigma210", k) <= con("ds2", k) && con("ds2", k) <= con("ds2-sigma1166", k); }},
      {"sigma = 1166 succeeds less often than sigma = 300 (8% vs 94%)",
       {"ds2", "ds2-sigma1166"},
       [&](int k) { return suc("ds2-sigma1166", k) < suc("ds2", k); }},
      {"C = 16 succeeds more often than C = 0.2 and C = 50 (94% vs 16%, 52%)",
       {"ds2", "ds2-C0.2", "ds2-C50"},
       [&](int k) { return suc("ds2", k) > std::max(suc("ds2-C0.2", k), suc("ds2-C50", k)); }},
      {"C = 50 succeeds more often than C = 0.2 (52% vs 16%)",
       {"ds2-C0.2", "ds2-C50"},
       [&](int k) { return suc("ds2-C50", k) > suc("ds2-C0.2", k); }},
      {"the velocity field raises the DS's convergence (Fig. 3 vs Fig. 4)",
       {"ds2", "ds2-no-vf"},
       [&](int k) { return con("ds2", k) > con("ds2-no-vf", k); }},
  };
  std::vector<TrendResult> out;
  for (const auto& c : claims) {
    bool ok = true;
    for (const char* n : c.needs) ok = ok && by.count(n);
    if (!ok) continue;
    TrendResult t;
    t.claim = c.text;
    const int draws = static_cast<int>(by[c.needs[0]]->draws.size());
    for (int k = 0; k < draws; ++k) {
      bool trained = true;
      for (const char* n : c.needs) trained = trained && by[n]->draws[static_cast<size_t>(k)].trained;
      if (!trained) continue;
      ++t.draws;
      t.holds += c.holds(k);
    }
    out.push_back(t);
  }
  return out;
}

namespace {

json range_json(const std::vector<double>& v) {
  return {{"median", median(v)},
          {"min", v.empty() ? 0.0 : *std::min_element(v.begin(), v.end())},
          {"max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end())}};
}

std::vector<double> over_draws(const ConfigResult& c, double AggregateMetrics::*field) {
  std::vector<double> v;
  for (const auto& d : c.draws)
    if (d.trained) v.push_back(d.aggregate.*field);
  return v;
}

std::string pct(double f) {
  std::ostringstream os;
  os.precision(0);
  os << std::fixed << 100.0 * f << "%";
  return os.str();
}

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os.precision(digits);
  os << std::fixed << v;
  return os.str();
}

}  // namespace

json to_json(const ExperimentResult& r, const Task& task) {
  json configs = json::array();
  for (const auto& c : r.configs) {
    json draws = json::array();
    for (const auto& d : c.draws) {
      json starts = json::array();
      for (size_t i = 0; i < d.starts.size(); ++i) {
        const auto& m = d.starts[i];
        starts.push_back({{"start", {task.starts[i](0), task.starts[i](1), task.starts[i](2)}},
                          {"status", to_string(m.status)},
                          {"success", m.success},
                          {"collided", m.collided},
                          {"left_boundary", m.left_boundary},
                          {"final_error", m.final_error},
                          {"path_length", m.path_length},
                          {"duration", m.duration},
                          {"max_speed", m.max_speed},
                          {"max_acceleration", m.max_acceleration},
                          {"max_speed_after_start", m.max_speed_after_start},
                          {"max_acceleration_after_start", m.max_acceleration_after_start},
                          {"clearance", m.clearance},
                          {"boundary_margin", m.boundary_margin}});
      }
      const auto& a = d.aggregate;
      json goal = json::array();
      for (Eigen::Index i = 0; i < d.goal.size(); ++i) goal.push_back(d.goal(i));
      draws.push_back({{"draw", d.draw},
                       {"trained", d.trained},
                       {"goal", goal},
                       {"error", d.error},
                       {"lodo_rms", d.lodo_rms},
                       {"con", a.convergence_rate},
                       {"suc", a.success_rate},
                       {"within_limits", a.within_limits},
                       {"within_limits_after_start", a.within_limits_after_start},
                       {"median_max_speed", a.max_speed},
                       {"median_max_acceleration", a.max_acceleration},
                       {"median_max_acceleration_after_start", a.max_acceleration_after_start},
                       {"median_final_error", a.median_final_error},
                       {"starts", starts}});
    }
    json paper = json::object();
    if (c.config.paper.con) paper["con"] = *c.config.paper.con;
    if (c.config.paper.suc) paper["suc"] = *c.config.paper.suc;
    const auto& vf = c.config.reproduction.velocity_field;
    const bool kind = !c.config.model_kind.empty();  // sigma and C chosen per draw by the kind's rule
    configs.push_back({{"name", c.config.name},
                       {"about", c.config.about},
                       {"model_type", to_string(c.config.model.type)},
                       {"model_kind", kind ? c.config.model_kind : std::string()},
                       {"avoid_obstacles", c.config.reproduction.modulation.enabled},
                       {"sigma", kind ? json() : json(c.config.model.lssvm.sigma)},
                       {"C", kind ? json() : json(c.config.model.lssvm.C)},
                       {"velocity_field_radius", vf.radius},
                       {"velocity_field_mode", to_string(vf.mode)},
                       {"max_acceleration", c.config.reproduction.max_acceleration},
                       {"training_rate", c.config.training_rate.value_or(task.demos.training_rate)},
                       {"paper", paper},
                       {"con", range_json(over_draws(c, &AggregateMetrics::convergence_rate))},
                       {"suc", range_json(over_draws(c, &AggregateMetrics::success_rate))},
                       {"draws", draws}});
  }
  json trends = json::array();
  for (const auto& t : r.trends) trends.push_back({{"claim", t.claim}, {"holds", t.holds}, {"draws", t.draws}});
  const json geometry = geometry_json(task);
  return {{"format", "lspbd-experiment"},
          {"version", 1},
          {"task", task.name},
          {"task_file", task.path.string()},
          {"draws", r.demos.size()},
          {"starts", task.starts.size()},
          {"limits", {{"speed", task.limits.speed}, {"acceleration", task.limits.acceleration}}},
          {"start_window", task.start_window},
          {"geometry", geometry},
          {"configs", configs},
          {"trends", trends}};
}

std::string summary_markdown(const ExperimentResult& r, const Task& task) {
  std::ostringstream md;
  const size_t K = r.demos.size();
  md << "# " << task.name << ": the paper's comparisons on our replica\n\n";
  md << task.starts.size() << " starts, " << K << " demonstration draw" << (K == 1 ? "" : "s")
     << " (draw 0: the task's file; the others generated with their own seeds). Our figures: median over the draws "
        "[min - max]. Paper: section 3.2.\n\n";
  md << "| config | what varies | paper con | ours con | paper suc | ours suc | max speed (mm/s) | max acc (mm/s^2) | "
        "max acc after "
     << fixed(task.start_window, 0) << " s | within limits | after start |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.configs) {
    auto cell = [&](double AggregateMetrics::*f) {
      const auto v = over_draws(c, f);
      if (v.empty()) return std::string("failed");
      return pct(median(v)) + " [" + pct(*std::min_element(v.begin(), v.end())) + " - " +
             pct(*std::max_element(v.begin(), v.end())) + "]";
    };
    auto med = [&](double AggregateMetrics::*f, int digits) { return fixed(median(over_draws(c, f)), digits); };
    md << "| " << c.config.name << " | " << c.config.about << " | "
       << (c.config.paper.con ? pct(*c.config.paper.con) : "-") << " | " << cell(&AggregateMetrics::convergence_rate)
       << " | " << (c.config.paper.suc ? pct(*c.config.paper.suc) : "-") << " | "
       << cell(&AggregateMetrics::success_rate) << " | " << med(&AggregateMetrics::max_speed, 1) << " | "
       << med(&AggregateMetrics::max_acceleration, 1) << " | "
       << med(&AggregateMetrics::max_acceleration_after_start, 1) << " | "
       << pct(median(over_draws(c, &AggregateMetrics::within_limits))) << " | "
       << pct(median(over_draws(c, &AggregateMetrics::within_limits_after_start))) << " |\n";
  }
  md << "\nSpeeds and accelerations: the median over the starts of each trajectory's maximum, then the median over "
        "the draws. Limits (the paper's velocity characteristic): "
     << task.limits.speed << " mm/s, " << task.limits.acceleration << " mm/s^2.\n\n";
  md << "## The paper's trends on our replica\n\n| trend | holds in | verdict |\n|---|---|---|\n";
  for (const auto& t : r.trends) {
    const double share = t.draws ? static_cast<double>(t.holds) / t.draws : 0.0;
    const char* verdict = share >= 0.8  ? "reproduced robustly"
                          : share > 0.2 ? "mixed: depends on the draw"
                                        : "not reproduced";
    md << "| " << t.claim << " | " << t.holds << " of " << t.draws << " draws | " << verdict << " |\n";
  }
  md << "\nA trend is \"reproduced robustly\" when it holds in at least 80% of the draws, \"not reproduced\" when in "
        "at most 20%.\n";
  for (const auto& c : r.configs)
    for (const auto& d : c.draws)
      if (!d.trained) md << "\n- " << c.config.name << ", draw " << d.draw << ": training failed: " << d.error;
  return md.str();
}

}  // namespace lspbd
