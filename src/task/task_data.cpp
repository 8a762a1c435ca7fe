// A task's demonstrations (as recorded, drawn, at the training rate) and its geometry as JSON: the parts of
// task.hpp that do not read the task file.
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd {
using detail::cat;

Demonstrations recorded_demonstrations(const Task& task, std::optional<unsigned> seed) {
  if (!seed) return read_demonstrations_csv(task.demos.file, {task.demos.columns});
  if (!task.demos.generator)
    throw InvalidArgument(cat(task.path.string(), ": demonstration draws need demonstrations.generator"));
  return generate_demonstrations(*task.demos.generator, *seed, task.demos.columns);
}

Demonstrations task_demonstrations(const Task& task, std::optional<unsigned> seed) {
  return at_training_rate(recorded_demonstrations(task, seed), task.demos.training_rate);
}

nlohmann::json geometry_json(const Task& task) {
  using nlohmann::json;
  auto v3 = [](const Eigen::Vector3d& v) { return json::array({v(0), v(1), v(2)}); };
  json obstacles = json::array();
  for (const auto& o : task.obstacles) {
    json j{{"name", o.name}};
    if (const auto* c = std::get_if<Cylinder>(&o.shape)) {
      j.update({{"type", "cylinder"},
                {"center", v3(c->center)},
                {"axis", v3(c->axis)},
                {"radius", c->radius},
                {"height", c->height}});
    } else if (const auto* b = std::get_if<Cuboid>(&o.shape)) {
      json rot = json::array();
      for (int i = 0; i < 3; ++i) rot.push_back(v3(b->rotation.row(i).transpose()));
      j.update({{"type", "cuboid"}, {"center", v3(b->center)}, {"size", v3(b->size)}, {"rotation", rot}});
    } else if (const auto* sp = std::get_if<Sphere>(&o.shape)) {
      j.update({{"type", "sphere"}, {"center", v3(sp->center)}, {"radius", sp->radius}});
    }
    obstacles.push_back(j);
  }
  json starts = json::array();
  for (const auto& st : task.starts) starts.push_back(v3(st));
  return json{{"obstacles", obstacles},
              {"boundary", {{"min", v3(task.boundary.min)}, {"max", v3(task.boundary.max)}}},
              {"tool_diameter", task.tool_diameter},
              {"axes", task.demos.columns},
              {"starts", starts},
              {"goal", task.reproduction.goal ? std::vector<double>(task.reproduction.goal->data(),
                                                                    task.reproduction.goal->data() +
                                                                        task.reproduction.goal->size())
                                              : std::vector<double>(task.demos.columns.size(), 0.0)},
              {"tol", task.reproduction.tol ? json(*task.reproduction.tol) : json(nullptr)},
              {"velocity_field_radius", task.reproduction.velocity_field.radius}};
}

}  // namespace lspbd
