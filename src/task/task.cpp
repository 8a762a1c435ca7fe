#include "lspbd/task/task.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/motion/registry.hpp"
#include "lspbd/task/sensors.hpp"
#include "task/detail/read_sensors.hpp"
#include "task/detail/yaml_reader.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Vector3d;

namespace {
using detail::Reader;

Eigen::Matrix3d rpy_deg(const Vector3d& rpy) {
  const Vector3d r = rpy * M_PI / 180.0;
  return (Eigen::AngleAxisd(r(2), Vector3d::UnitZ()) * Eigen::AngleAxisd(r(1), Vector3d::UnitY()) *
          Eigen::AngleAxisd(r(0), Vector3d::UnitX()))
      .toRotationMatrix();
}

Obstacle read_obstacle(const Reader& rd, const YAML::Node& n, const std::string& path) {
  Obstacle o;
  o.name = n["name"] ? rd.string(n, path, "name") : path;
  const std::string type = rd.string(n, path, "type");
  if (type == "cylinder") {
    rd.keys(n, path, {"name", "type", "center", "axis", "radius", "height", "velocity", "known"});
    Cylinder c;
    c.center = rd.vec3(n["center"], path + ".center");
    c.axis = n["axis"] ? rd.vec3(n["axis"], path + ".axis") : Vector3d::UnitX();
    if (c.axis.norm() < 1e-12) rd.fail(n["axis"], path + ".axis", "must not be zero");
    c.axis.normalize();
    c.radius = rd.positive(n, path, "radius");
    c.height = rd.positive(n, path, "height");
    o.shape = c;
  } else if (type == "cuboid") {
    rd.keys(n, path, {"name", "type", "center", "size", "rpy", "velocity", "known"});
    Cuboid b;
    b.center = rd.vec3(n["center"], path + ".center");
    b.size = rd.vec3(n["size"], path + ".size");
    if (!(b.size.minCoeff() > 0)) rd.fail(n["size"], path + ".size", "every edge must be > 0");
    if (n["rpy"]) b.rotation = rpy_deg(rd.vec3(n["rpy"], path + ".rpy"));
    o.shape = b;
  } else if (type == "sphere") {
    rd.keys(n, path, {"name", "type", "center", "radius", "velocity", "known"});
    Sphere s;
    s.center = rd.vec3(n["center"], path + ".center");
    s.radius = rd.positive(n, path, "radius");
    o.shape = s;
  } else {
    rd.fail(n["type"], path + ".type", "'" + type + "' is not one of cylinder, cuboid, sphere");
  }
  // A moving obstacle: at time t it is at center + velocity * t (task units per second).
  if (n["velocity"]) o.velocity = rd.vec3(n["velocity"], path + ".velocity");
  return o;
}

std::vector<Vector3d> read_starts(const Reader& rd, const YAML::Node& n) {
  rd.keys(n, "starts", {"line", "grid", "list"});
  if (n.size() != 1) rd.fail(n, "starts", "give exactly one of line, grid, list");
  std::vector<Vector3d> out;
  if (const auto l = n["line"]) {
    rd.keys(l, "starts.line", {"from", "to", "step"});
    const Vector3d a = rd.vec3(l["from"], "starts.line.from"), b = rd.vec3(l["to"], "starts.line.to");
    const double step = rd.positive(l, "starts.line", "step");
    const double len = (b - a).norm();
    const double how_many = std::floor(len / step + 1e-9) + 1;  // checked before any cast to int
    if (how_many > 100000) rd.fail(l, "starts.line", cat(how_many, " starts: more than 100000"));
    const int count = static_cast<int>(how_many);
    const Vector3d unit = len > 0 ? Vector3d((b - a) / len) : Vector3d::Zero();
    for (int i = 0; i < count; ++i) out.push_back(a + (i * step) * unit);  // exact on axis-aligned lines
  } else if (const auto gr = n["grid"]) {
    rd.keys(gr, "starts.grid", {"min", "max", "step"});
    const Vector3d lo = rd.vec3(gr["min"], "starts.grid.min"), hi = rd.vec3(gr["max"], "starts.grid.max");
    const double step = rd.positive(gr, "starts.grid", "step");
    if (!(hi.array() >= lo.array()).all()) rd.fail(gr, "starts.grid", "max must be >= min on every axis");
    const Eigen::Array3d how_many = ((hi - lo).array() / step + 1e-9).floor() + 1;  // checked before the cast
    if (how_many.prod() > 100000) rd.fail(gr, "starts.grid", "more than 100000 starts");
    const Eigen::Array3i cnt = how_many.cast<int>();
    for (int i = 0; i < cnt(0); ++i)
      for (int j = 0; j < cnt(1); ++j)
        for (int k = 0; k < cnt(2); ++k) out.push_back(lo + step * Vector3d(i, j, k));
  } else {
    const auto list = n["list"];
    if (!list.IsSequence() || list.size() == 0) rd.fail(list, "starts.list", "expected a non-empty list of points");
    for (size_t i = 0; i < list.size(); ++i) out.push_back(rd.vec3(list[i], cat("starts.list[", i, "]")));
  }
  return out;
}

KinestheticGenerator read_generator(const Reader& rd, const YAML::Node& n) {
  const std::string p = "demonstrations.generator";
  rd.keys(n, p,
          {"paths", "rate", "speed", "speed_variation", "ramp", "via_jitter", "noise", "tremble", "tremble_duration",
           "hold", "seed", "tremor", "timestamp_jitter", "dropouts", "dropout_samples", "dropout_kind", "spike_offset",
           "length_scale"});
  KinestheticGenerator g;
  const auto paths = n["paths"];
  if (!paths || !paths.IsSequence() || paths.size() == 0)
    rd.fail(paths ? paths : n, p + ".paths", "expected a list of paths");
  g.paths.clear();
  for (size_t i = 0; i < paths.size(); ++i) {
    const auto path = paths[i];
    const std::string key = cat(p, ".paths[", i, "]");
    if (!path.IsSequence() || path.size() < 2) rd.fail(path, key, "expected a list of at least 2 points");
    std::vector<Vector3d> via;
    for (size_t j = 0; j < path.size(); ++j) via.push_back(rd.vec3(path[j], cat(key, "[", j, "]")));
    g.paths.push_back(via);
  }
  g.rate = rd.positive(n, p, "rate", g.rate);
  g.speed = rd.positive(n, p, "speed", g.speed);
  g.speed_variation = rd.non_negative(n, p, "speed_variation", g.speed_variation);
  if (g.speed_variation > 0.7) rd.fail(n["speed_variation"], p + ".speed_variation", "must be <= 0.7");
  g.ramp = rd.non_negative(n, p, "ramp", g.ramp);
  if (const auto j = n["via_jitter"]) {
    g.via_jitter = j.IsSequence() ? rd.vec3(j, p + ".via_jitter") : Vector3d::Constant(rd.number(n, p, "via_jitter"));
    if (!(g.via_jitter.minCoeff() >= 0)) rd.fail(j, p + ".via_jitter", "must be >= 0");
  }
  g.noise = rd.non_negative(n, p, "noise", g.noise);
  g.tremble_duration = rd.positive(n, p, "tremble_duration", g.tremble_duration);
  g.hold = rd.non_negative(n, p, "hold", g.hold);
  if (const auto t = n["tremble"]) {
    if (!t.IsSequence()) rd.fail(t, p + ".tremble", "expected a list of amplitudes");
    g.tremble.clear();
    for (size_t i = 0; i < t.size(); ++i) {
      const double a = rd.to_number(t[i], cat(p, ".tremble[", i, "]"));
      if (!(a >= 0)) rd.fail(t[i], cat(p, ".tremble[", i, "]"), "must be >= 0");
      g.tremble.push_back(a);
    }
  }
  g.seed = static_cast<unsigned>(rd.whole(n, p, "seed", 1.0, 0, 4294967295.0));
  // The artefacts of a real recording (docs/design.md, "Task files"); every one off unless given.
  g.tremor = rd.non_negative(n, p, "tremor", g.tremor);
  g.timestamp_jitter = rd.non_negative(n, p, "timestamp_jitter", g.timestamp_jitter);
  g.dropouts = static_cast<int>(rd.whole(n, p, "dropouts", g.dropouts, 0, 10000));
  if (const auto r = n["dropout_samples"]) {  // [min, max], or one number for both
    const std::string key = p + ".dropout_samples";
    if (r.IsSequence()) {
      if (r.size() != 2) rd.fail(r, key, "expected [min, max] or one number");
      for (size_t i = 0; i < 2; ++i) {
        const double v = rd.to_number(r[i], cat(key, "[", i, "]"));
        if (!(v >= 1 && v <= 1e6) || v != std::floor(v))
          rd.fail(r[i], cat(key, "[", i, "]"), cat("must be a whole number from 1 to 1e6, got ", v));
        g.dropout_samples[i] = static_cast<int>(v);
      }
    } else {
      g.dropout_samples.fill(static_cast<int>(rd.whole(n, p, "dropout_samples", 1, 1, 1e6)));
    }
    if (g.dropout_samples[1] < g.dropout_samples[0]) rd.fail(r, key, "max must be >= min");
  }
  if (n["dropout_kind"]) {
    const std::string kind = rd.string(n, p, "dropout_kind");
    try {
      g.dropout_kind = dropout_kind_from_string(kind);
    } catch (const InvalidArgument&) {
      rd.fail(n["dropout_kind"], p + ".dropout_kind", "'" + kind + "' is not one of gap, skip, hold, spike, mixed");
    }
  }
  if (const auto r = n["spike_offset"]) {  // [min, max] units, or one number for both
    const std::string key = p + ".spike_offset";
    if (r.IsSequence()) {
      if (r.size() != 2) rd.fail(r, key, "expected [min, max] or one number");
      for (size_t i = 0; i < 2; ++i) {
        g.spike_offset[i] = rd.to_number(r[i], cat(key, "[", i, "]"));
        if (!(g.spike_offset[i] >= 0)) rd.fail(r[i], cat(key, "[", i, "]"), "must be >= 0");
      }
    } else {
      g.spike_offset.fill(rd.non_negative(n, p, "spike_offset", 0));
    }
    if (g.spike_offset[1] < g.spike_offset[0]) rd.fail(r, key, "max must be >= min");
  }
  g.length_scale = rd.positive(n, p, "length_scale", g.length_scale);
  return g;
}

}  // namespace

namespace {

// frame, axes, tool, limits and boundary: the space the task is judged in.
std::vector<std::string> read_space(const Reader& rd, const YAML::Node& root, Task& t) {
  if (const auto f = root["frame"]) {
    rd.keys(f, "frame", {"position", "rpy"});
    t.X_BG.translation() = rd.vec3(f["position"], "frame.position");
    if (f["rpy"]) t.X_BG.linear() = rpy_deg(rd.vec3(f["rpy"], "frame.rpy"));
  }
  std::vector<std::string> axes{"x", "y", "z"};
  if (const auto a = root["axes"]) {
    if (!a.IsSequence() || a.size() != 3) rd.fail(a, "axes", "expected the 3 demonstration columns of x', y', z'");
    for (size_t i = 0; i < 3; ++i)
      if (!a[i].IsScalar()) rd.fail(a[i], cat("axes[", i, "]"), "expected a column name");
    axes = {rd.text(a[0], "axes[0]"), rd.text(a[1], "axes[1]"), rd.text(a[2], "axes[2]")};
  }
  const auto tool = root["tool"];
  if (!tool) rd.fail(root, "tool", "is missing (tool: {diameter: ...})");
  rd.keys(tool, "tool", {"diameter"});
  t.tool_diameter = rd.non_negative(tool, "tool", "diameter", -1.0);
  if (const auto l = root["limits"]) {
    rd.keys(l, "limits", {"speed", "acceleration"});
    t.limits.speed = rd.positive(l, "limits", "speed", t.limits.speed);
    t.limits.acceleration = rd.positive(l, "limits", "acceleration", t.limits.acceleration);
  }
  if (const auto b = root["boundary"]) {
    rd.keys(b, "boundary", {"min", "max"});
    t.boundary.min = rd.vec3(b["min"], "boundary.min");
    t.boundary.max = rd.vec3(b["max"], "boundary.max");
    if (!(t.boundary.max.array() > t.boundary.min.array()).all())
      rd.fail(b, "boundary", "max must be > min on every axis");
  }
  return axes;
}

// obstacles and starts (inside the boundary).
void read_scene(const Reader& rd, const YAML::Node& root, Task& t) {
  if (const auto obs = root["obstacles"]) {
    if (!obs.IsSequence()) rd.fail(obs, "obstacles", "expected a list");
    for (size_t i = 0; i < obs.size(); ++i) {
      const std::string path = cat("obstacles[", i, "]");
      t.obstacles.push_back(read_obstacle(rd, obs[i], path));
      bool known = true;
      if (const auto k = obs[i]["known"]; k && (!k.IsScalar() || !YAML::convert<bool>::decode(k, known)))
        rd.fail(k, path + ".known", "expected true or false (false: only the sensors see it)");
      t.obstacle_known.push_back(known);
    }
  }
  if (const auto s = root["sensors"]) t.cameras = read_sensors(rd, s, t.camera_watch);
  const auto starts = root["starts"];
  if (!starts) rd.fail(root, "starts", "is missing");
  t.starts = read_starts(rd, starts);
  for (size_t i = 0; i < t.starts.size(); ++i)
    if (!t.boundary.contains(t.starts[i]))
      rd.fail(starts, "starts", cat("start ", i + 1, " (", t.starts[i].transpose(), ") is outside the boundary"));
}

DemoSource read_demos(const Reader& rd, const YAML::Node& root, const std::filesystem::path& path,
                      std::vector<std::string> axes, TaskLoad mode) {
  const auto d = root["demonstrations"];
  if (!d) rd.fail(root, "demonstrations", "is missing");
  rd.keys(d, "demonstrations", {"file", "training_rate", "generator"});
  DemoSource s;
  s.file = rd.string(d, "demonstrations", "file");
  if (s.file.is_relative()) s.file = path.parent_path() / s.file;
  s.columns = std::move(axes);
  s.training_rate = rd.non_negative(d, "demonstrations", "training_rate", 0.0);
  if (const auto g = d["generator"]) s.generator = read_generator(rd, g);
  if (mode == TaskLoad::RequireDemos && !std::filesystem::exists(s.file))
    rd.fail(d["file"], "demonstrations.file",
            cat("'", s.file.string(), "' does not exist",
                s.generator ? " (make it with `lspbd generate-demos --task " + path.string() + "`)" : ""));
  return s;
}

// model: {type: <a registry kind>, sigma, C, stride}; sigma and C as the kind needs them.
void read_model(const Reader& rd, const YAML::Node& root, Task& t) {
  const auto m = root["model"];
  if (!m) rd.fail(root, "model", "is missing");
  rd.keys(m, "model", {"type", "sigma", "C", "stride"});
  const ModelKind* kind = nullptr;
  try {
    kind = &model_kind(rd.string(m, "model", "type"));
  } catch (const InvalidArgument& e) {
    rd.fail(m["type"], "model.type", e.what());
  }
  t.model_kind = kind->name;
  // The LS-SVM formalisms have no rule for sigma and C; the other kinds choose them when they are left out.
  if (kind->learner == "lssvm" || m["sigma"] || m["C"]) {
    t.learn.sigma = rd.positive(m, "model", "sigma");
    t.learn.C = rd.positive(m, "model", "C");
    t.model.lssvm = {*t.learn.sigma, *t.learn.C};
  }
  if (kind->learner == "lssvm") t.model.type = kind->type;
  t.model.stride = t.learn.stride = static_cast<int>(rd.whole(m, "model", "stride", 1.0, 1, 1e6));
  t.model.goal = t.learn.goal = Eigen::VectorXd::Zero(3);  // the goal frame is at the target
}

ReproductionOptions read_reproduction(const Reader& rd, const YAML::Node& r, Task& t) {
  ReproductionOptions o;
  rd.keys(
      r, "reproduction",
      {"dt", "t_max", "tol", "pace", "velocity_field", "time_scale", "max_acceleration", "acceleration_limit_duration",
       "max_speed", "stall_speed", "stall_time", "avoid_obstacles", "safety_margin"});
  if (const auto a = r["avoid_obstacles"]) {
    bool on = false;
    if (!a.IsScalar() || !YAML::convert<bool>::decode(a, on))
      rd.fail(a, "reproduction.avoid_obstacles", "expected true or false");
    t.avoid_obstacles = on;
  }
  t.safety_margin = rd.non_negative(r, "reproduction", "safety_margin", 0.0);
  o.max_speed = rd.non_negative(r, "reproduction", "max_speed", 0.0);
  if (r["dt"]) o.dt = rd.positive(r, "reproduction", "dt");
  if (r["t_max"]) o.t_max = rd.positive(r, "reproduction", "t_max");
  if (o.dt && o.t_max && *o.dt > *o.t_max)
    rd.fail(r["dt"], "reproduction.dt", cat("is longer than reproduction.t_max (", *o.dt, " > ", *o.t_max, " s)"));
  if (r["tol"]) o.tol = rd.positive(r, "reproduction", "tol");
  if (const auto a = r["pace"]) {
    bool on = true;
    if (!a.IsScalar() || !YAML::convert<bool>::decode(a, on)) rd.fail(a, "reproduction.pace", "expected true or false");
    o.pace.enabled = on;
  }
  o.time_scale = rd.positive(r, "reproduction", "time_scale", 1.0);
  o.max_acceleration = rd.non_negative(r, "reproduction", "max_acceleration", 0.0);
  o.acceleration_limit_duration =
      rd.positive(r, "reproduction", "acceleration_limit_duration", o.acceleration_limit_duration);
  if (r["stall_speed"]) o.stall_speed = rd.non_negative(r, "reproduction", "stall_speed", 0.0);
  o.stall_time = rd.positive(r, "reproduction", "stall_time", o.stall_time);
  if (const auto v = r["velocity_field"]) {
    rd.keys(v, "reproduction.velocity_field", {"radius", "mode", "min_rate"});
    o.velocity_field.radius = rd.non_negative(v, "reproduction.velocity_field", "radius", 0.0);
    o.velocity_field.min_rate =
        rd.non_negative(v, "reproduction.velocity_field", "min_rate", o.velocity_field.min_rate);
    if (v["mode"]) {
      try {
        o.velocity_field.mode =
            velocity_field_mode_from_string(rd.string(v, "reproduction.velocity_field", "mode").c_str());
      } catch (const InvalidArgument& e) {
        rd.fail(v["mode"], "reproduction.velocity_field.mode", e.what());
      }
    }
  }
  return o;
}

// No start and not the goal inside an obstacle inflated by the avoidance margin, at t = 0 (a moving obstacle
// may pass over them later: the modulation handles that). Obstacles may touch or overlap each other.
void check_clear(const Reader& rd, const YAML::Node& root, const Task& t) {
  const double margin = avoidance_margin(t);
  const std::string inflated = cat("inflated by ", margin, " (the tool's radius ", t.tool_diameter / 2,
                                   " + reproduction.safety_margin ", t.safety_margin, ")");
  for (size_t k = 0; k < t.obstacles.size(); ++k) {
    const Obstacle& o = t.obstacles[k];
    const double goal = signed_distance(o, Vector3d::Zero());  // the goal is the task frame's origin
    if (goal < margin)
      rd.fail(root["obstacles"][k], cat("obstacles[", k, "]"),
              cat("the goal (the task frame's origin) is inside obstacle '", o.name, "' ", inflated,
                  ": its distance is ", goal, "; move the obstacle or the frame"));
    for (size_t i = 0; i < t.starts.size(); ++i) {
      const double d = signed_distance(o, t.starts[i]);
      if (d < margin)
        rd.fail(root["starts"], "starts",
                cat("start ", i + 1, " (", t.starts[i].transpose(), ") is inside obstacle '", o.name, "' ", inflated,
                    ": its distance is ", d, "; move the start or the obstacle"));
    }
  }
}

void read_experiment(const Reader& rd, const YAML::Node& e, Task& t) {
  rd.keys(e, "experiment", {"draws", "start_window"});
  t.draws = static_cast<int>(rd.whole(e, "experiment", "draws", 10.0, 1, 1000));
  t.start_window = rd.non_negative(e, "experiment", "start_window", t.start_window);
}

Task read_task(const std::filesystem::path& path, TaskLoad mode) {
  const std::string file = path.string();
  const std::string text = read_file(path);
  std::vector<YAML::Node> docs;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    detail::EventLimit limit(file, detail::Reader::kMaxNodes);
    while (parser.HandleNextDocument(limit)) {
    }
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw InputError(cat(file, " line ", e.mark.line + 1, ": not valid YAML: ", e.msg));
  }
  // A second document would be ignored silently: the reader refuses it, and keys given twice (yaml-cpp
  // keeps the last without a word).
  if (docs.size() > 1)
    throw InputError(
        cat(file, " line ", docs[1].Mark().line + 1, ": a second YAML document ('---'); a task file is one document"));
  const YAML::Node root = docs.empty() ? YAML::Node() : docs[0];
  const Reader rd(file);
  rd.no_duplicate_keys(root, "");
  if (!root.IsMap()) throw InputError(cat(file, ": a task file is a mapping of keys (name, obstacles, ...)"));
  rd.keys(root, "",
          {"name", "frame", "axes", "tool", "limits", "boundary", "obstacles", "sensors", "starts", "demonstrations",
           "model", "reproduction", "experiment", "robot"});
  Task t;
  t.path = path;
  t.name = root["name"] ? rd.string(root, "", "name") : path.stem().string();
  const std::vector<std::string> axes = read_space(rd, root, t);
  read_scene(rd, root, t);
  t.demos = read_demos(rd, root, path, axes, mode);
  read_model(rd, root, t);
  if (const auto r = root["reproduction"]) t.reproduction = read_reproduction(rd, r, t);
  if (const auto e = root["experiment"]) read_experiment(rd, e, t);
  if (const auto r = root["robot"]) {
    rd.keys(r, "robot", {"on_contact", "resume"});
    if (r["on_contact"]) {
      t.on_contact = rd.string(r, "robot", "on_contact");
      if (t.on_contact != "stop" && t.on_contact != "reflex" && t.on_contact != "compliant" && t.on_contact != "ignore")
        rd.fail(
            r["on_contact"], "robot.on_contact",
            "'" + t.on_contact + "' is not one of stop, reflex, compliant, ignore (what the arm does on a contact)");
    }
    if (r["resume"]) {
      t.resume = rd.string(r, "robot", "resume");
      if (t.resume != "auto" && t.resume != "here" && t.resume != "return" && t.resume != "never")
        rd.fail(r["resume"], "robot.resume",
                "'" + t.resume +
                    "' is not one of auto, here, return, never (where the motion carries on after a contact "
                    "reaction)");
    }
  }
  check_clear(rd, root, t);
  return t;
}

}  // namespace

Task load_task(const std::filesystem::path& path, TaskLoad mode) {
  try {
    return read_task(path, mode);
  } catch (const YAML::Exception& e) {  // a conversion the checks above did not foresee: still the file's fault
    throw InputError(cat(path.string(), " line ", e.mark.line + 1, ": ", e.msg));
  }
}

double avoidance_margin(const Task& task) noexcept { return 0.5 * task.tool_diameter + task.safety_margin; }

ReproductionOptions avoiding(const Task& task, ReproductionOptions options) {
  options.modulation.enabled = true;
  options.modulation.margin = avoidance_margin(task);
  options.obstacles = known_obstacles(task);  // the controller's: an unknown one only as the sensors see it
  for (Obstacle& o : options.obstacles) o.velocity.setZero();  // held still at t = 0; reproduce_among moves them
  // The workspace boundary guards the motion too (the reference slides along a wall instead of crossing it),
  // unless the options bring their own box.
  const bool bounded = (task.boundary.min.array() > -1e300).any() || (task.boundary.max.array() < 1e300).any();
  if (bounded && !options.workspace_min && !options.workspace_max) {
    options.workspace_min = task.boundary.min;
    options.workspace_max = task.boundary.max;
  }
  return options;
}

ReproductionOptions task_reproduction(const Task& task) {
  return task.avoid_obstacles ? avoiding(task, task.reproduction) : task.reproduction;
}

Reproduction reproduce_task(const Task& task, const MotionModel& model, const Eigen::Ref<const Eigen::VectorXd>& start,
                            const ReproductionOptions& options, SensedRun* seen) {
  if (!task.cameras.empty() || has_unknown_obstacles(task))
    return reproduce_sensed(task, model, start, options, 1, seen, seen != nullptr);
  return reproduce_among(model, start, options, task.obstacles);
}

std::unique_ptr<MotionModel> learn_task_model(const Task& task, const Demonstrations& demos, LearnReport* report) {
  // The task's goal is its frame's origin: demonstrations that end far from it were recorded in another
  // frame, and a model learnt from them would be pulled to a goal they never reach.
  if (!demos.demos.empty() && demos.dim() == 3) {
    const Vector3d end = demos.mean_final_position();
    double extent = 0;
    for (const auto& d : demos.demos) extent = std::max(extent, d.x.rowwise().norm().maxCoeff());
    if (end.norm() > 0.1 * extent)
      throw InvalidArgument(cat(task.path.string(), ": the demonstrations end at (", end(0), ", ", end(1), ", ", end(2),
                                ") on average, ", end.norm(),
                                " from the task's goal; a task's demonstrations are in its goal frame, whose "
                                "origin is the goal: subtract the goal from them (and set frame.position to the "
                                "goal in the robot's base)"));
  }
  return learn_model(task.model_kind, demos, task.learn, report);
}

}  // namespace lspbd
