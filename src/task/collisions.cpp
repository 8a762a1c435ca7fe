// What a task's runs tell their user about the obstacles: every run whose tool entered one.
#include "core/detail/format.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd {
using detail::cat;

std::vector<std::string> collision_warnings(const std::vector<Reproduction>& runs, const Task& task) {
  std::vector<std::string> out;
  const double radius = task.tool_diameter / 2;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Reproduction& r = runs[i];
    const double depth = radius - r.clearance;  // of the tool into the obstacle: > 0 when it entered
    if (!(depth > 0)) continue;
    out.push_back(cat("run ", i + 1, ": the tool enters obstacle '", r.nearest_obstacle, "' ",
                      detail::short_number(depth), " ", task.unit, " deep at t = ", detail::short_number(r.clearance_time),
                      " s (its centre ", detail::short_number(r.clearance), " ", task.unit,
                      " from the surface, the tool's radius ", detail::short_number(radius), ")"));
  }
  return out;
}

}  // namespace lspbd
