// The viewer's data: scenes gathered from a task, its runs' files, and the self-contained page.
#include "lspbd/task/view.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <regex>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;
using nlohmann::json;

namespace {

json v3(const Eigen::Vector3d& v) { return json::array({v(0), v(1), v(2)}); }

json row_json(const Eigen::MatrixXd& M, Eigen::Index i, const std::vector<Eigen::Index>& cols) {
  json r = json::array();
  for (const Eigen::Index c : cols) r.push_back(M(i, c));
  return r;
}

// The index of column `name` of `table`, or -1.
Eigen::Index column(const NamedMatrix& table, const std::string& name) {
  const auto it = std::find(table.names.begin(), table.names.end(), name);
  return it == table.names.end() ? -1 : static_cast<Eigen::Index>(it - table.names.begin());
}

std::vector<Eigen::Index> columns(const NamedMatrix& table, const std::vector<std::string>& names,
                                  const std::string& where) {
  std::vector<Eigen::Index> out;
  for (const auto& n : names) {
    const Eigen::Index c = column(table, n);
    if (c < 0) {
      std::string all;
      for (const auto& m : names) all += (all.empty() ? "" : ",") + m;
      throw InputError(cat(where, ": no column '", n, "' (expected the columns ", all, ")"));
    }
    out.push_back(c);
  }
  return out;
}

json series(const Eigen::MatrixXd& M, Eigen::Index first, Eigen::Index end, Eigen::Index t_col,
            const std::vector<Eigen::Index>& cols, Eigen::Index max_points = 0) {
  // Long rollouts without times are thinned to max_points (ends kept): the page draws them as lines only.
  const Eigen::Index n = end - first;
  const Eigen::Index step = max_points > 0 && n > max_points ? (n + max_points - 1) / max_points : 1;
  json t = json::array(), p = json::array();
  for (Eigen::Index i = first; i < end; i += step) {
    if (t_col >= 0) t.push_back(M(i, t_col));
    p.push_back(row_json(M, i, cols));
  }
  if (step > 1 && (n - 1) % step != 0) {
    p.push_back(row_json(M, end - 1, cols));
    if (t_col >= 0) t.push_back(M(end - 1, t_col));
  }
  json s{{"p", p}};
  if (t_col >= 0) s["t"] = t;
  return s;
}

std::string inline_base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned a = static_cast<unsigned char>(bytes[i]);
    const unsigned b = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const unsigned c = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    const unsigned w = (a << 16) | (b << 8) | c;
    out += k[(w >> 18) & 63];
    out += k[(w >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(w >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[w & 63] : '=';
  }
  return out;
}

// The URDF's mesh files, read relative to its folder, so that the page needs no network or file access.
json urdf_meshes(const std::string& urdf, const std::filesystem::path& file) {
  json meshes = json::object();
  static const std::regex mesh(R"(<mesh[^>]*filename\s*=\s*"([^"]+)\")");
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), mesh); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    if (name.rfind("package://", 0) == 0)
      throw InputError(cat(file.string(), ": mesh '", name,
                           "' is a ROS package path; give the URDF with paths relative to its folder"));
    const std::filesystem::path path =
        name.rfind("file://", 0) == 0 ? std::filesystem::path(name.substr(7)) : file.parent_path() / name;
    meshes[name] = inline_base64(read_file(path));
  }
  return meshes;
}

json simulation_view(const std::filesystem::path& dir, const std::filesystem::path& urdf,
                     const std::optional<std::filesystem::path>& task_file) {
  const json metrics = json::parse(read_file(dir / "metrics.json"), nullptr, false);
  if (metrics.is_discarded() || !metrics.is_object())
    throw InputError(cat((dir / "metrics.json").string(), ": not JSON (lspbd simulate writes it)"));
  std::filesystem::path tf;
  if (task_file) {
    tf = *task_file;
  } else if (metrics.contains("task") && metrics["task"].is_string()) {
    tf = metrics["task"].get<std::string>();
  } else {
    throw InputError(cat((dir / "metrics.json").string(), ": no key 'task'; give the task with --task"));
  }
  const Task task = load_task(tf, TaskLoad::AllowMissingDemos);
  std::vector<std::string> joints;
  if (metrics.contains("joint_limits") && metrics["joint_limits"].is_array())
    for (const auto& j : metrics["joint_limits"])
      if (j.contains("joint") && j["joint"].is_string()) joints.push_back(j["joint"]);
  json scene = task_scene(task);
  scene["title"] =
      cat(task.name.empty() ? tf.stem().string() : task.name, ": simulation (", dir.filename().string(), ")");
  const NamedMatrix log = read_matrix_csv(dir / "sim.csv");
  add_simulation_log(scene, log, joints, task, ViewArm{urdf});
  if (metrics.contains("intruder") && metrics["intruder"].is_object() && metrics["intruder"].contains("radius") &&
      metrics["intruder"]["radius"].is_number())
    add_intruder_log(scene, log, metrics["intruder"]["radius"].get<double>());
  if (metrics.contains("status")) scene["note"] = cat("status ", metrics["status"].dump());
  return view_document(json::array({scene}));
}

json experiment_view(const std::filesystem::path& dir, const json& results,
                     const std::optional<std::filesystem::path>& task_file) {
  std::filesystem::path tf;
  if (task_file)
    tf = *task_file;
  else if (results.contains("task_file") && results["task_file"].is_string())
    tf = results["task_file"].get<std::string>();
  else
    throw InputError(cat((dir / "results.json").string(), ": no key 'task_file'; give the task with --task"));
  const Task task = load_task(tf, TaskLoad::AllowMissingDemos);
  std::optional<Demonstrations> training;
  if (std::filesystem::exists(dir / "training_demos.csv"))
    training = read_demonstrations_csv(dir / "training_demos.csv");
  std::vector<std::pair<std::string, NamedMatrix>> trajectories;
  if (results.contains("configs") && results["configs"].is_array())
    for (const auto& c : results["configs"]) {
      if (!c.contains("name") || !c["name"].is_string()) continue;
      const std::string name = c["name"];
      const auto file = dir / "trajectories" / (name + ".csv");
      if (std::filesystem::exists(file)) trajectories.emplace_back(name, read_matrix_csv(file));
    }
  json scene = experiment_scene(task, training ? &*training : nullptr, trajectories);
  scene["title"] = cat(task.name, ": experiment (", dir.filename().string(), ")");
  return view_document(json::array({scene}));
}

json lasa_view(const std::filesystem::path& dir) {
  json scenes = json::array();
  std::vector<std::filesystem::path> shapes;
  for (const auto& e : std::filesystem::directory_iterator(dir / "rollouts"))
    if (e.is_directory() && std::filesystem::exists(e.path() / "demos.csv")) shapes.push_back(e.path());
  std::sort(shapes.begin(), shapes.end());
  for (const auto& s : shapes) {
    const NamedMatrix demos = read_matrix_csv(s / "demos.csv");
    const std::string where = (s / "demos.csv").string();
    std::vector<std::string> names;
    for (size_t i = 3; i < demos.names.size() && demos.names[i].rfind("d_", 0) != 0; ++i)
      names.push_back(demos.names[i]);
    if (names.empty()) throw InputError(cat(where, ": no position columns after split,demo,t"));
    const auto cols = columns(demos, names, where);
    const Eigen::Index split = column(demos, "split"), id = column(demos, "demo"), t = column(demos, "t");
    if (split < 0 || id < 0 || t < 0) throw InputError(cat(where, ": expected the columns split,demo,t first"));
    json scene{{"title", s.filename().string()},
               {"dim", static_cast<int>(names.size())},
               {"axes", names},
               {"unit", "mm (LASA)"},
               {"demonstrations", json::array()},
               {"reproductions", json::array()}};
    Eigen::Vector3d goal = Eigen::Vector3d::Zero();
    int ends = 0;
    const Eigen::MatrixXd& M = demos.values;
    for (Eigen::Index i = 0; i < M.rows();) {
      Eigen::Index j = i;
      while (j < M.rows() && M(j, id) == M(i, id) && M(j, split) == M(i, split)) ++j;
      json d = series(M, i, j, t, cols);
      d["name"] = cat(M(i, split) == 0 ? "train demo " : "test demo ", M(i, id));
      scene["demonstrations"].push_back(d);
      for (size_t k = 0; k < cols.size() && k < 3; ++k) goal(static_cast<Eigen::Index>(k)) += M(j - 1, cols[k]);
      ++ends, i = j;
    }
    // The benchmark's goal: where the demonstrations end (the protocol's attractor).
    if (ends) goal /= ends;
    scene["goal"] = names.size() == 2 ? json::array({goal(0), goal(1)}) : v3(goal);
    std::vector<std::filesystem::path> methods;
    for (const auto& e : std::filesystem::directory_iterator(s))
      if (const std::string f = e.path().filename().string();
          f.size() > 13 && f.compare(f.size() - 13, 13, "_rollouts.csv") == 0)
        methods.push_back(e.path());
    std::sort(methods.begin(), methods.end());
    for (const auto& m : methods) {
      const NamedMatrix r = read_matrix_csv(m);
      const auto rc = columns(r, names, m.string());
      const Eigen::Index kind = column(r, "kind"), index = column(r, "index"), sp = column(r, "split");
      if (kind < 0 || index < 0 || sp < 0) throw InputError(cat(m.string(), ": expected the columns kind,split,index"));
      const Eigen::MatrixXd& R = r.values;
      for (Eigen::Index i = 0; i < R.rows();) {
        Eigen::Index j = i;
        while (j < R.rows() && R(j, kind) == R(i, kind) && R(j, index) == R(i, index) && R(j, sp) == R(i, sp)) ++j;
        if (R(i, kind) == 0) {  // the rollouts from the demonstrations' starts (the grid's are the figures')
          json x = series(R, i, j, -1, rc, 400);
          const std::string stem = m.stem().string();
          x["group"] = stem.substr(0, stem.size() - 9);  // the method: <method>_rollouts
          scene["reproductions"].push_back(x);
        }
        i = j;
      }
    }
    scenes.push_back(scene);
  }
  if (scenes.empty()) throw InputError(cat((dir / "rollouts").string(), ": no shape folder with a demos.csv"));
  return view_document(scenes);
}

}  // namespace

json demonstrations_json(const Demonstrations& demos) {
  json out = json::array();
  for (const auto& d : demos.demos) {
    json p = json::array(), t = json::array();
    for (Eigen::Index i = 0; i < d.samples(); ++i) {
      json r = json::array();
      for (Eigen::Index k = 0; k < d.x.cols(); ++k) r.push_back(d.x(i, k));
      p.push_back(r);
      t.push_back(d.t(i));
    }
    out.push_back({{"name", cat("demo ", d.id)}, {"t", t}, {"p", p}});
  }
  return out;
}

json experiment_scene(const Task& task, const Demonstrations* training,
                      const std::vector<std::pair<std::string, NamedMatrix>>& trajectories) {
  json scene = task_scene(task);
  scene["title"] = cat(task.name, ": experiment");
  if (training) scene["demonstrations"] = demonstrations_json(*training);  // what the models learned from
  for (const auto& [name, table] : trajectories) add_trajectory_table(scene, table, task.demos.columns, name);
  return scene;
}

json task_scene(const Task& task) {
  const bool two_d = task.demos.columns.size() == 2;
  json scene{{"title", task.name},
             {"dim", two_d ? 2 : 3},
             {"axes", task.demos.columns},
             {"unit", "mm"},
             {"tool_radius", task.tool_diameter / 2}};
  // The goal: the reproduction's when the task sets one, else the goal frame's origin (the model's goal).
  if (task.reproduction.goal) {
    json g = json::array();
    for (Eigen::Index i = 0; i < task.reproduction.goal->size(); ++i) g.push_back((*task.reproduction.goal)(i));
    scene["goal"] = g;
  } else {
    scene["goal"] = two_d ? json::array({0.0, 0.0}) : json::array({0.0, 0.0, 0.0});
  }
  const json geometry = geometry_json(task);
  json obstacles = geometry["obstacles"];
  for (size_t i = 0; i < obstacles.size(); ++i) {
    obstacles[i]["velocity"] = v3(task.obstacles[i].velocity);
    if (i < task.obstacle_known.size() && !task.obstacle_known[i]) obstacles[i]["known"] = false;
  }
  scene["obstacles"] = obstacles;
  scene["workspace"] = geometry["boundary"];
  scene["starts"] = geometry["starts"];
  scene["demonstrations"] =
      std::filesystem::exists(task.demos.file) ? demonstrations_json(recorded_demonstrations(task)) : json::array();
  scene["reproductions"] = json::array();
  return scene;
}

void add_trajectory_table(json& scene, const NamedMatrix& table, const std::vector<std::string>& names,
                          const std::string& group) {
  const auto cols = columns(table, names, group);
  const Eigen::Index start = column(table, "start"), t = column(table, "t");
  if (start < 0 || t < 0) throw InputError(cat(group, ": expected the columns start,t (a trajectory table)"));
  if (!scene.contains("reproductions")) scene["reproductions"] = json::array();
  const Eigen::MatrixXd& M = table.values;
  for (Eigen::Index i = 0; i < M.rows();) {
    Eigen::Index j = i;
    while (j < M.rows() && M(j, start) == M(i, start)) ++j;
    json r = series(M, i, j, t, cols, 2000);  // at most 2000 points a run: the page stays a few MB
    r["name"] = cat(group, " from start ", M(i, start));
    r["group"] = group;
    scene["reproductions"].push_back(r);
    i = j;
  }
}

void add_simulation_log(json& scene, const NamedMatrix& log, const std::vector<std::string>& joint_names,
                        const Task& task, const ViewArm& arm) {
  std::vector<std::string> q_names;
  for (size_t j = 0; j < joint_names.size(); ++j) q_names.push_back(cat("q", j + 1));
  const auto q = columns(log, q_names, "sim.csv");
  const auto ref = columns(log, {"ref_x", "ref_y", "ref_z"}, "sim.csv");
  const auto tool = columns(log, {"tool_x", "tool_y", "tool_z"}, "sim.csv");
  const auto tc = columns(log, {"t", "contact"}, "sim.csv");
  const Eigen::MatrixXd& M = log.values;
  const Eigen::Index n = M.rows();
  json reference = series(M, 0, n, tc[0], ref), measured = series(M, 0, n, tc[0], tool);
  reference.update({{"name", "reference"}, {"group", "reference (controller)"}});
  measured.update({{"name", "tool"}, {"group", "tool (measured)"}});
  scene["reproductions"].push_back(reference);
  scene["reproductions"].push_back(measured);
  json contacts = json::array();
  for (Eigen::Index i = 0; i < n;) {
    if (!(M(i, tc[1]) > 0)) {
      ++i;
      continue;
    }
    Eigen::Index j = i;
    double peak = 0;
    for (; j < n && M(j, tc[1]) > 0; ++j) peak = std::max(peak, M(j, tc[1]));
    contacts.push_back({{"t", M(i, tc[0])}, {"p", row_json(M, i, tool)}, {"force", peak}, {"until", M(j - 1, tc[0])}});
    i = j;
  }
  scene["contacts"] = contacts;
  const std::string urdf = read_file(arm.urdf);
  // The base in the task frame: the inverse of X_BG with its translation in task units (the file's).
  const Eigen::Matrix4d X_GB = task.X_BG.inverse().matrix();
  json base = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) base.push_back(X_GB(r, c));  // column-major, as three.js reads it
  json qs = json::array();
  for (Eigen::Index i = 0; i < n; ++i) qs.push_back(row_json(M, i, q));
  json t = json::array();
  for (Eigen::Index i = 0; i < n; ++i) t.push_back(M(i, tc[0]));
  scene["arm"] = {{"urdf", urdf},
                  {"meshes", urdf_meshes(urdf, arm.urdf)},
                  {"joints", joint_names},
                  {"base", base},
                  {"scale", 1.0 / arm.unit},
                  {"t", t},
                  {"q", qs}};
}

void add_intruder_log(json& scene, const NamedMatrix& log, double radius) {
  if (column(log, "intruder_x") < 0) return;
  const auto c = columns(log, {"intruder_x", "intruder_y", "intruder_z"}, "sim.csv");
  json s = series(log.values, 0, log.values.rows(), columns(log, {"t"}, "sim.csv")[0], c);
  s["radius"] = radius;
  scene["intruder"] = s;
}

json view_of_folder(const std::filesystem::path& dir, const std::filesystem::path& urdf,
                    const std::optional<std::filesystem::path>& task_file) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(cat(dir.string(), ": not a folder (give the --out folder of simulate, experiment or lasa)"));
  if (std::filesystem::exists(dir / "sim.csv")) return simulation_view(dir, urdf, task_file);
  if (std::filesystem::exists(dir / "results.json")) {
    const json r = json::parse(read_file(dir / "results.json"), nullptr, false);
    if (!r.is_discarded() && r.is_object() && r.value("format", "") == "lspbd-experiment")
      return experiment_view(dir, r, task_file);
    if (std::filesystem::is_directory(dir / "rollouts")) return lasa_view(dir);
  }
  throw InputError(cat(dir.string(),
                       ": holds none of sim.csv (lspbd simulate), results.json with trajectories/ (lspbd experiment) "
                       "or rollouts/ (lspbd lasa); give the --out folder of one of them"));
}

json view_document(json scenes) {
  return json{{"format", "lspbd-view"}, {"version", 1}, {"scenes", std::move(scenes)}};
}

std::string view_html(const json& document, std::string_view bundle, const std::string& title) {
  // Inside <script> the text must not close the element. JSON: "</" becomes "<\/" and "<!--" "<\u0021--"
  // (the same strings). The script: only "</script" can close it, and in the bundle it can only stand in a
  // string literal, where "<\/script" is the same string.
  std::string data = document.dump();
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");
  for (size_t at = data.find("<!--"); at != std::string::npos; at = data.find("<!--", at + 6))
    data.replace(at, 4, "<\\u0021--");
  std::string script(bundle);
  for (size_t at = 0; (at = script.find("</", at)) != std::string::npos; at += 3) {
    std::string next = script.substr(at + 2, 6);
    std::transform(next.begin(), next.end(), next.begin(), [](unsigned char c) { return std::tolower(c); });
    if (next == "script") script.replace(at, 2, "<\\/");
  }
  std::string t = title;
  for (auto [c, e] : std::map<char, std::string>{{'&', "&amp;"}, {'<', "&lt;"}, {'>', "&gt;"}})
    for (size_t at = t.find(c); at != std::string::npos; at = t.find(c, at + e.size())) t.replace(at, 1, e);
  return cat("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>", t,
             "</title>\n<style>\nhtml,body{margin:0;height:100%;overflow:hidden;font:13px sans-serif}\n"
             "#lspbd-ui{position:absolute;top:8px;left:8px;background:rgba(255,255,255,.85);padding:6px;"
             "border-radius:4px;z-index:1}\n#lspbd-ui>*{margin-right:6px;vertical-align:middle}\n"
             "#time{width:320px}\n#legend{margin-top:4px}\n.swatch{display:inline-block;width:12px;height:12px;"
             "margin-right:4px;vertical-align:middle}\ncanvas{display:block}\n</style></head>\n<body>\n"
             "<div id=\"lspbd-ui\"></div>\n<script id=\"lspbd-data\" type=\"application/json\">",
             data, "</script>\n<script>\n", script, "\n</script>\n</body></html>\n");
}

}  // namespace lspbd
