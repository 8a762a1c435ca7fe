#include "lspbd/benchmark/lasa.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/detail/format.hpp"
#include "core/detail/parallel.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/motion/gmr.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/learn/model_selection.hpp"
#include "lspbd/motion/stable_ds.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

// ---- protocol ----

bool is_multi_pattern(const std::string& shape) { return shape.rfind("Multi_Models", 0) == 0; }

std::vector<std::string> lasa_shapes_in(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(cat(dir.string(), ": not a directory (give the folder with the LASA .mat files)"));
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mat") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError(cat(dir.string(), ": no .mat files (is this a copy of the LASA dataset?)"));
  return names;
}

namespace {
Demonstration subsample(const Demonstration& d, int n) {
  std::vector<Index> rows;
  for (Index i = 0; i < d.samples(); i += n) rows.push_back(i);
  Demonstration s;
  s.id = d.id;
  s.t = d.t(rows);
  s.x = d.x(rows, Eigen::all);
  if (d.xdot.size()) s.xdot = d.xdot(rows, Eigen::all);
  if (d.xddot.size()) s.xddot = d.xddot(rows, Eigen::all);
  return s;
}
}  // namespace

LasaShape load_lasa_shape(const std::filesystem::path& dir, const std::string& name, const LasaProtocol& p) {
  const std::filesystem::path file = dir / (name + ".mat");
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    std::string known;
    try {
      for (const auto& s : lasa_shapes_in(dir)) known += (known.empty() ? "" : ", ") + s;
    } catch (const InputError&) {
      known = "none";
    }
    throw InputError(cat(file.string(), ": no such shape file (shapes in ", dir.string(), ": ", known, ")"));
  }
  const Demonstrations all = read_lasa_mat(file);
  if (p.subsample < 1) throw InvalidArgument(cat("LASA protocol: subsample must be >= 1, got ", p.subsample));
  LasaShape s;
  s.name = name;
  s.train.names = s.test.names = all.names;
  auto take = [&](const std::vector<int>& idx, Demonstrations& into) {
    for (int i : idx) {
      if (i < 0 || i >= static_cast<int>(all.demos.size()))
        throw InputError(
            cat(file.string(), ": the protocol needs demo ", i + 1, " but the file has ", all.demos.size()));
      into.demos.push_back(subsample(all.demos[static_cast<size_t>(i)], p.subsample));
    }
  };
  take(p.train, s.train);
  take(p.test, s.test);
  VectorXd goal = VectorXd::Zero(all.dim());
  for (const auto& d : all.demos) goal += d.x.row(d.samples() - 1).transpose();
  s.goal = goal / static_cast<double>(all.demos.size());
  for (const auto& d : s.train.demos) s.start_distance += (d.x.row(0).transpose() - s.goal).norm();
  s.start_distance /= static_cast<double>(s.train.demos.size());
  s.train.validate();
  s.test.validate();
  return s;
}

Rollout lasa_rollout(const MotionModel& model, const Eigen::Ref<const VectorXd>& start,
                     const Eigen::Ref<const VectorXd>& start_velocity, const VelocityFieldParams& field,
                     const LasaProtocol& p, int fixed_steps, double dt) {
  const int steps = fixed_steps > 0 ? fixed_steps : p.max_steps;
  ReproductionOptions o;
  o.dt = fixed_steps > 0 && dt > 0 ? dt : p.dt;
  o.t_max = (steps + 1) * *o.dt;
  o.tol = 1e-12;  // the protocol's stop rule decides, not a tolerance
  o.velocity_field = field;
  o.stall_speed = 1e-300;
  o.stall_time = 1e9;
  o.divergence_radius = 1e12;
  MotionGenerator gen(model, o);
  if (model.type() == ModelType::SecondOrderDs)
    gen.reset(start, start_velocity);
  else
    gen.reset(start);
  std::vector<VectorXd> xs{gen.position()};
  Rollout r;
  int slow = 0;
  for (int k = 0; k < steps; ++k) {
    const Status st = gen.step();
    xs.push_back(gen.position());
    if (fixed_steps <= 0) {
      slow = gen.velocity().norm() < p.stop_speed ? slow + 1 : 0;
      if (slow >= p.stop_steps) {
        r.stopped_slow = true;
        break;
      }
    }
    if (st != Status::Running && st != Status::Converged) break;
    if (st == Status::Converged && fixed_steps <= 0) {
      r.stopped_slow = true;  // at the goal to 1e-12: at rest
      break;
    }
  }
  r.x.resize(static_cast<Index>(xs.size()), start.size());
  for (size_t i = 0; i < xs.size(); ++i) r.x.row(static_cast<Index>(i)) = xs[i].transpose();
  return r;
}

// ---- methods ----

const std::vector<std::string>& lasa_methods() {
  static const std::vector<std::string> m = {"lssvm-ds1",   "lssvm-ds1-vf", "lssvm-ds2",
                                             "lssvm-prior", "lssvm-clf",    "gmr"};
  return m;
}

const std::vector<AnchorMetric>& seds_anchor() {
  // Published SEDS figures on the 26 single-pattern shapes (mean; test std) under the "seds" protocol.
  static const std::vector<AnchorMetric> a = {
      {"rmse", 3.58, 6.34, 6.71}, {"e_dot", 0.066, 0.099, 0.062}, {"dtwd", 2782, 3954, 7411}};
  return a;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

MatrixXd stack(const Demonstrations& d, bool velocities) {
  Index n = 0;
  for (const auto& demo : d.demos) n += demo.samples();
  MatrixXd M(n, d.dim());
  Index r = 0;
  for (const auto& demo : d.demos) {
    M.middleRows(r, demo.samples()) = velocities ? demo.xdot : demo.x;
    r += demo.samples();
  }
  return M;
}

struct Box {
  VectorXd lo, hi;
};
Box enlarged_box(const LasaShape& s, double margin) {
  const MatrixXd train = stack(s.train, false), test = stack(s.test, false);
  MatrixXd all(train.rows() + test.rows(), s.goal.size());
  all << train, test;
  Box b{all.colwise().minCoeff().transpose(), all.colwise().maxCoeff().transpose()};
  const VectorXd w = b.hi - b.lo;
  b.lo -= margin / 2 * w;
  b.hi += margin / 2 * w;
  return b;
}

std::vector<VectorXd> grid_points(const Box& b, int n) {
  const Index d = b.lo.size();
  std::vector<VectorXd> pts;
  long total = 1;
  for (Index j = 0; j < d; ++j) total *= n;
  for (long k = 0; k < total; ++k) {
    VectorXd x(d);
    long r = k;
    for (Index j = 0; j < d; ++j) {
      const int i = static_cast<int>(r % n);
      r /= n;
      x(j) = n == 1 ? (b.lo(j) + b.hi(j)) / 2 : b.lo(j) + (b.hi(j) - b.lo(j)) * i / (n - 1);
    }
    pts.push_back(x);
  }
  return pts;
}

// Trains one method on the shape's training demos with the stated rules.
void train_method(MethodResult& m, const LasaShape& s, const LasaOptions& o, const MethodResult* ds1,
                  const MethodResult* prior) {
  const auto t0 = Clock::now();
  const DemoSummary summary = summarise_demos(s.train, s.goal, 1);
  const double R = o.field_radius_share * s.start_distance;
  auto grid_fit = [&](ModelType type) {
    const TrainingPairs p = training_pairs(s.train, type, s.goal);
    GridSearchOptions g;
    for (double f : o.sigma_factors) g.sigmas.push_back(f * summary.extent);
    g.Cs = o.Cs;
    g.threads = o.threads;
    const GridSearchResult r = select_by_block_cv(p.X, p.Y, p.block, g);
    m.settings = {{"sigma", r.best.sigma}, {"C", r.best.C}, {"lodo_rms", r.best_score}, {"on_edge", r.on_edge}};
    return std::make_unique<LssvmMotionModel>(type, s.train.names, s.goal, summary, Lssvm::fit(p.X, p.Y, r.best));
  };
  if (m.method == "lssvm-ds1" || (m.method == "lssvm-ds1-vf" && !ds1)) {
    m.model = grid_fit(ModelType::FirstOrderDs);
  } else if (m.method == "lssvm-ds1-vf") {
    const auto& lm = dynamic_cast<const LssvmMotionModel&>(*ds1->model);
    m.model = std::make_unique<LssvmMotionModel>(lm.type(), lm.names(), lm.goal(), lm.demos(), lm.regressor());
    m.settings = ds1->settings;
  } else if (m.method == "lssvm-ds2") {
    m.model = grid_fit(ModelType::SecondOrderDs);
  } else if (m.method == "lssvm-prior" || m.method == "lssvm-clf") {
    StableDsOptions so;
    so.goal = s.goal;
    so.clf = m.method == "lssvm-clf";
    so.sigma_factors = o.sigma_factors;
    so.Cs = o.Cs;
    so.threads = o.threads;
    so.floor_radius = R;
    if (prior && so.clf) {  // the residual's grid search is the prior's; only the CLF is new
      so.lssvm = LssvmParams{prior->settings.at("sigma"), prior->settings.at("C"), false};
    }
    StableDsReport rep;
    m.model = train_stable_ds(s.train, so, &rep);
    m.settings = {{"sigma", rep.lssvm.sigma}, {"C", rep.lssvm.C}, {"margin", rep.margin}};
    if (std::isfinite(rep.lodo_rms)) m.settings["lodo_rms"] = rep.lodo_rms, m.settings["on_edge"] = rep.on_edge;
    if (prior && so.clf) m.settings["lodo_rms"] = prior->settings.at("lodo_rms");
    if (so.clf) {
      const auto& sm = dynamic_cast<const StableDsModel&>(*m.model);
      m.settings["clf_terms"] = rep.clf_terms;
      m.settings["clf_violated_share"] = rep.violated_share;
      m.settings["gamma"] = sm.correction().gamma;
      m.settings["v0"] = sm.correction().v0;
      m.settings["floor_radius"] = sm.correction().r;
    }
  } else if (m.method == "gmr") {
    GmrTrainOptions go;
    go.goal = s.goal;
    go.max_components = o.gmr_max_components;
    auto g = train_gmr(s.train, go);
    m.settings = {{"components", g->gmm().components()},
                  {"on_edge", g->gmm().components() == o.gmr_max_components && o.gmr_max_components > 1}};
    m.model = std::move(g);
  } else {
    throw InvalidArgument(cat("LASA: method '", m.method, "' is not one of ", [] {
      std::string all;
      for (const auto& n : lasa_methods()) all += (all.empty() ? "" : ", ") + n;
      return all;
    }()));
  }
  const bool field =
      m.method == "lssvm-ds1-vf" || m.method == "lssvm-ds2" || m.method == "lssvm-prior" || m.method == "lssvm-clf";
  m.field.radius = field ? R : 0.0;
  if (field) m.settings["field_radius"] = R;
  m.train_seconds = seconds_since(t0);
}

SplitMetrics evaluate_split(const MethodResult& m, const Demonstrations& demos, const LasaShape& s,
                            const LasaOptions& o, std::vector<MatrixXd>& rollouts, MatrixXd* predictions) {
  SplitMetrics r;
  const MotionModel& model = *m.model;
  if (model.type() == ModelType::FirstOrderDs) {
    const MatrixXd X = stack(demos, false), V = stack(demos, true);
    const MatrixXd F = model.evaluate_rows(X);
    r.rmse = velocity_rmse(F, V);
    r.e_dot = velocity_direction_error(F, V);
    if (predictions) *predictions = F;
  }
  const int n = static_cast<int>(demos.demos.size());
  std::vector<double> dtw(static_cast<size_t>(n)), sea(static_cast<size_t>(n)), fin(static_cast<size_t>(n));
  rollouts.assign(static_cast<size_t>(n), MatrixXd());
  const double reach = o.protocol.reach_share * s.start_distance;
  detail::parallel_for(2 * n, o.threads, [&](int job) {
    const int k = job / 2;
    const Demonstration& d = demos.demos[static_cast<size_t>(k)];
    if (job % 2 == 0) {
      const Index i0 = std::min<Index>(o.protocol.start_index, d.samples() - 1);
      Rollout ro = lasa_rollout(model, d.x.row(i0).transpose(), d.xdot.row(i0).transpose(), m.field, o.protocol);
      dtw[static_cast<size_t>(k)] = dtw_distance(ro.x, d.x);
      fin[static_cast<size_t>(k)] = (ro.x.row(ro.x.rows() - 1).transpose() - s.goal).norm();
      rollouts[static_cast<size_t>(k)] = std::move(ro.x);
    } else {
      const double dt = (d.t(d.samples() - 1) - d.t(0)) / static_cast<double>(d.samples() - 1);
      const Rollout ro = lasa_rollout(model, d.x.row(0).transpose(), d.xdot.row(0).transpose(), m.field, o.protocol,
                                      static_cast<int>(d.samples() - 1), dt);
      sea[static_cast<size_t>(k)] = swept_error_area(ro.x, d.x);
    }
  });
  auto mean = [](const std::vector<double>& v) {
    double t = 0;
    for (double x : v) t += x;
    return v.empty() ? 0.0 : t / static_cast<double>(v.size());
  };
  r.dtwd = mean(dtw);
  r.sea = mean(sea);
  r.final_distance = mean(fin);
  int reached = 0;
  for (double f : fin) reached += f < reach;
  r.reached = n > 0 ? static_cast<double>(reached) / n : 0.0;
  return r;
}

}  // namespace

ShapeResult run_lasa_shape(const LasaShape& shape, const LasaOptions& o) {
  ShapeResult res;
  res.shape = shape;
  res.grid_margin = o.protocol.grid_margin;
  if (shape.goal.size() > 3) throw InvalidArgument("LASA: grid convergence is defined for 2-D and 3-D shapes only");
  // The same grid of starts for every method.
  const std::vector<VectorXd> starts = grid_points(enlarged_box(shape, o.protocol.grid_margin), o.protocol.start_grid);
  const double reach = o.protocol.reach_share * shape.start_distance;
  for (const auto& name : o.methods) {
    MethodResult m;
    m.method = name;
    const MethodResult *ds1 = nullptr, *prior = nullptr;
    for (const auto& done : res.methods) {
      if (done.method == "lssvm-ds1") ds1 = &done;
      if (done.method == "lssvm-prior") prior = &done;
    }
    train_method(m, shape, o, ds1, prior);
    m.train = evaluate_split(m, shape.train, shape, o, m.train_rollouts, nullptr);
    m.test = evaluate_split(m, shape.test, shape, o, m.test_rollouts, &m.test_predictions);
    m.grid_rollouts.assign(starts.size(), MatrixXd());
    std::vector<int> ok(starts.size(), 0);
    detail::parallel_for(static_cast<int>(starts.size()), o.threads, [&](int i) {
      const VectorXd& x0 = starts[static_cast<size_t>(i)];
      Rollout ro = lasa_rollout(*m.model, x0, VectorXd::Zero(x0.size()), m.field, o.protocol);
      ok[static_cast<size_t>(i)] = (ro.x.row(ro.x.rows() - 1).transpose() - shape.goal).norm() < reach;
      m.grid_rollouts[static_cast<size_t>(i)] = std::move(ro.x);
    });
    int reached = 0;
    for (int v : ok) reached += v;
    m.grid_convergence = starts.empty() ? 0.0 : static_cast<double>(reached) / static_cast<double>(starts.size());
    if (o.progress)
      o.progress(cat(shape.name, " ", name, ": test RMSE ", m.test.rmse ? cat(*m.test.rmse) : std::string("-"),
                     ", DTWD ", m.test.dtwd, ", grid ", 100 * m.grid_convergence, "%"));
    res.methods.push_back(std::move(m));
  }
  return res;
}

// ---- reports ----

namespace {

json split_json(const SplitMetrics& s) {
  json j{{"dtwd", s.dtwd}, {"sea", s.sea}, {"final_distance", s.final_distance}, {"reached", s.reached}};
  j["rmse"] = s.rmse ? json(*s.rmse) : json(nullptr);
  j["e_dot"] = s.e_dot ? json(*s.e_dot) : json(nullptr);
  return j;
}

struct Stat {
  double mean = 0, std = 0;
  int n = 0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    for (double x : v) s.std += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(s.std / (s.n - 1));
  }
  return s;
}

// Metric getters shared by the JSON summary and the Markdown table.
struct MetricDef {
  const char* name;
  std::function<std::optional<double>(const MethodResult&)> get;
};
const std::vector<MetricDef>& metric_defs() {
  static const std::vector<MetricDef> defs = {
      {"test_rmse", [](const MethodResult& m) { return m.test.rmse; }},
      {"test_e_dot", [](const MethodResult& m) { return m.test.e_dot; }},
      {"test_dtwd", [](const MethodResult& m) { return std::optional<double>(m.test.dtwd); }},
      {"test_sea", [](const MethodResult& m) { return std::optional<double>(m.test.sea); }},
      {"test_final_distance", [](const MethodResult& m) { return std::optional<double>(m.test.final_distance); }},
      {"test_reached", [](const MethodResult& m) { return std::optional<double>(m.test.reached); }},
      {"train_rmse", [](const MethodResult& m) { return m.train.rmse; }},
      {"train_e_dot", [](const MethodResult& m) { return m.train.e_dot; }},
      {"train_dtwd", [](const MethodResult& m) { return std::optional<double>(m.train.dtwd); }},
      {"grid_convergence", [](const MethodResult& m) { return std::optional<double>(m.grid_convergence); }},
      {"train_seconds", [](const MethodResult& m) { return std::optional<double>(m.train_seconds); }},
  };
  return defs;
}

// Mean and std over the single-pattern shapes (the anchor's population), per method and metric.
std::map<std::string, std::map<std::string, Stat>> over_shapes(const std::vector<ShapeResult>& results,
                                                               const std::vector<std::string>& methods, bool multi) {
  std::map<std::string, std::map<std::string, Stat>> out;
  for (const auto& method : methods)
    for (const auto& def : metric_defs()) {
      std::vector<double> v;
      for (const auto& r : results) {
        if (is_multi_pattern(r.shape.name) != multi) continue;
        for (const auto& m : r.methods)
          if (m.method == method)
            if (auto x = def.get(m)) v.push_back(*x);
      }
      if (!v.empty()) out[method][def.name] = stat(v);
    }
  return out;
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

json to_json(const std::vector<ShapeResult>& results, const LasaOptions& o) {
  const LasaProtocol& p = o.protocol;
  json j{{"format", "lspbd-lasa-results"},
         {"version", 1},
         {"protocol",
          {{"name", p.name},
           {"train_demos", p.train},
           {"test_demos", p.test},
           {"subsample", p.subsample},
           {"dt", p.dt},
           {"max_steps", p.max_steps},
           {"stop_speed", p.stop_speed},
           {"stop_steps", p.stop_steps},
           {"start_index", p.start_index},
           {"start_grid", p.start_grid},
           {"grid_margin", p.grid_margin},
           {"reach_share", p.reach_share}}},
         {"rules",
          {{"sigma_factors", o.sigma_factors},
           {"Cs", o.Cs},
           {"field_radius_share", o.field_radius_share},
           {"gmr_max_components", o.gmr_max_components}}}};
  json anchor = json::object();
  for (const auto& a : seds_anchor())
    anchor[a.metric] = {{"train", a.train}, {"test", a.test}, {"test_std", a.test_std}};
  j["seds_anchor"] = {{"shapes", 26}, {"metrics", anchor}};
  json shapes = json::array();
  for (const auto& r : results) {
    json ms = json::object();
    for (const auto& m : r.methods)
      ms[m.method] = {{"settings", m.settings},           {"train", split_json(m.train)},
                      {"test", split_json(m.test)},       {"grid_convergence", m.grid_convergence},
                      {"train_seconds", m.train_seconds}, {"velocity_field_radius", m.field.radius}};
    shapes.push_back({{"name", r.shape.name},
                      {"multi_pattern", is_multi_pattern(r.shape.name)},
                      {"start_distance", r.shape.start_distance},
                      {"methods", ms}});
  }
  j["shapes"] = shapes;
  for (bool multi : {false, true}) {
    json summary = json::object();
    for (const auto& [method, metrics] : over_shapes(results, o.methods, multi))
      for (const auto& [metric, s] : metrics)
        summary[method][metric] = {{"mean", s.mean}, {"std", s.std}, {"shapes", s.n}};
    j[multi ? "summary_multi_pattern" : "summary"] = summary;
  }
  return j;
}

std::string lasa_summary_markdown(const std::vector<ShapeResult>& results, const LasaOptions& o) {
  std::ostringstream md;
  const auto single = over_shapes(results, o.methods, false);
  int n_single = 0;
  for (const auto& r : results) n_single += !is_multi_pattern(r.shape.name);
  md << "# LASA handwriting benchmark, protocol `" << o.protocol.name << "`\n\n"
     << "Demos 1-4 train, 5-7 test; every " << o.protocol.subsample << "nd sample; raw units. Mean +- std over the "
     << n_single << " single-pattern shapes run (the SEDS anchor: the 26 single-pattern shapes of the full dataset). "
     << "Every setting chosen by a stated rule on the training demos (docs/lasa.md).\n\n";
  auto cell = [&](const std::string& method, const char* metric, int prec = 3) -> std::string {
    const auto it = single.find(method);
    if (it == single.end() || !it->second.count(metric)) return "-";
    const Stat& s = it->second.at(metric);
    return fmt(s.mean, prec) + " +- " + fmt(s.std, prec);
  };
  md << "| method | test RMSE | test e_dot | test DTWD | test SEA | test reached | grid convergence | train RMSE | "
        "train e_dot | train DTWD |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : o.methods)
    md << "| " << m << " | " << cell(m, "test_rmse") << " | " << cell(m, "test_e_dot") << " | "
       << cell(m, "test_dtwd", 4) << " | " << cell(m, "test_sea", 4) << " | " << cell(m, "test_reached") << " | "
       << cell(m, "grid_convergence") << " | " << cell(m, "train_rmse") << " | " << cell(m, "train_e_dot") << " | "
       << cell(m, "train_dtwd", 4) << " |\n";
  md << "| SEDS (published, 26 shapes) | ";
  for (const auto& a : seds_anchor()) md << fmt(a.test, 4) << " +- " << fmt(a.test_std, 4) << " | ";
  md << "- | - | - | ";
  for (const auto& a : seds_anchor()) md << fmt(a.train, 4) << " | ";
  md << "\n\n";
  // Who beats the anchor on all three test metrics, with every grid start converging.
  md << "Beats SEDS on test RMSE, e_dot and DTWD (means) with 100% grid convergence on every shape:";
  bool any = false;
  for (const auto& m : o.methods) {
    const auto it = single.find(m);
    if (it == single.end() || !it->second.count("test_rmse")) continue;
    const auto& s = it->second;
    bool all_grid = true;
    for (const auto& r : results)
      for (const auto& mr : r.methods)
        if (mr.method == m && !is_multi_pattern(r.shape.name) && mr.grid_convergence < 1) all_grid = false;
    if (s.at("test_rmse").mean < 6.34 && s.at("test_e_dot").mean < 0.099 && s.at("test_dtwd").mean < 3954 && all_grid) {
      md << " " << m;
      any = true;
    }
  }
  md << (any ? "" : " none") << ".\n\n## Per shape (test RMSE / e_dot / DTWD / grid convergence)\n\n| shape |";
  for (const auto& m : o.methods) md << " " << m << " |";
  md << "\n|---|";
  for (size_t i = 0; i < o.methods.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& r : results) {
    md << "| " << r.shape.name << " |";
    for (const auto& m : r.methods)
      md << " " << (m.test.rmse ? fmt(*m.test.rmse) : "-") << " / " << (m.test.e_dot ? fmt(*m.test.e_dot) : "-")
         << " / " << fmt(m.test.dtwd, 4) << " / " << fmt(100 * m.grid_convergence, 3) << "% |";
    md << "\n";
  }
  md << "\n## Settings chosen per shape\n\n";
  for (const auto& r : results) {
    md << "- " << r.shape.name << ":";
    for (const auto& m : r.methods) {
      md << " " << m.method << " (";
      bool first = true;
      for (const auto& [k, v] : m.settings) {
        md << (first ? "" : ", ") << k << "=" << fmt(v);
        first = false;
      }
      md << ");";
    }
    md << "\n";
  }
  return md.str();
}

void write_lasa_rollouts(const std::filesystem::path& out, const ShapeResult& r) {
  const std::filesystem::path dir = out / "rollouts" / r.shape.name;
  std::filesystem::create_directories(dir);
  const auto& names = r.shape.train.names;
  const Index d = static_cast<Index>(names.size());
  {  // the subsampled demos, train then test (split 0 / 1)
    std::vector<std::string> cols = {"split", "demo", "t"};
    for (const auto& n : names) cols.push_back(n);
    for (const auto& n : names) cols.push_back("d_" + n);
    std::vector<Eigen::RowVectorXd> rows;
    for (int split = 0; split < 2; ++split)
      for (const auto& demo : (split ? r.shape.test : r.shape.train).demos)
        for (Index i = 0; i < demo.samples(); ++i) {
          Eigen::RowVectorXd row(3 + 2 * d);
          row << split, demo.id, demo.t(i), demo.x.row(i), demo.xdot.row(i);
          rows.push_back(row);
        }
    MatrixXd M(static_cast<Index>(rows.size()), 3 + 2 * d);
    for (size_t i = 0; i < rows.size(); ++i) M.row(static_cast<Index>(i)) = rows[i];
    write_matrix_csv(dir / "demos.csv", {cols, M});
  }
  const Box box = enlarged_box(r.shape, r.grid_margin);  // the field over the box of the grid starts
  for (const auto& m : r.methods) {
    // kind 0: the DTWD rollouts of the train (split 0) and test (split 1) demos; kind 1: grid starts.
    std::vector<std::string> cols = {"kind", "split", "index", "step"};
    for (const auto& n : names) cols.push_back(n);
    Index total = 0;
    for (const auto& x : m.train_rollouts) total += x.rows();
    for (const auto& x : m.test_rollouts) total += x.rows();
    for (const auto& x : m.grid_rollouts) total += x.rows();
    MatrixXd M(total, 4 + d);
    Index row = 0;
    auto put = [&](const std::vector<MatrixXd>& set, int kind, int split) {
      for (size_t k = 0; k < set.size(); ++k)
        for (Index i = 0; i < set[k].rows(); ++i, ++row) {
          M.row(row).head(4) << kind, split, static_cast<double>(k), static_cast<double>(i);
          M.row(row).tail(d) = set[k].row(i);
        }
    };
    put(m.train_rollouts, 0, 0);
    put(m.test_rollouts, 0, 1);
    put(m.grid_rollouts, 1, -1);
    write_matrix_csv(dir / (m.method + "_rollouts.csv"), {cols, M});
    if (m.test_predictions.size()) {
      std::vector<std::string> pc;
      for (const auto& n : names) pc.push_back("f_" + n);
      write_matrix_csv(dir / (m.method + "_predictions.csv"), {pc, m.test_predictions});
    }
    if (m.model->type() == ModelType::FirstOrderDs && d == 2) {  // the learned field on a 40 x 40 grid
      const std::vector<VectorXd> pts = grid_points(box, 40);
      MatrixXd X(static_cast<Index>(pts.size()), 2);
      for (size_t i = 0; i < pts.size(); ++i) X.row(static_cast<Index>(i)) = pts[i].transpose();
      MatrixXd F = m.model->evaluate_rows(X);
      MatrixXd T(X.rows(), 4);
      T << X, F;
      write_matrix_csv(dir / (m.method + "_field.csv"), {{names[0], names[1], "f_" + names[0], "f_" + names[1]}, T});
    }
  }
}

}  // namespace lspbd
