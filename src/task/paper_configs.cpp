// The paper's comparisons of section 3.2 as experiment configurations, and the stable models beside them.
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/task/experiment.hpp"

namespace lspbd {
using detail::cat;

std::vector<ExperimentConfig> paper_configs(const Task& task) {
  std::vector<ExperimentConfig> out;
  auto add = [&](std::string name, std::string about, ModelType type, double sigma, double C, PaperFigure paper) {
    ExperimentConfig c;
    c.name = std::move(name);
    c.about = std::move(about);
    c.model = task.model;
    c.model.type = type;
    c.model.lssvm = {sigma, C};
    c.reproduction = task.reproduction;
    c.reproduction.modulation = {};  // the paper's motion, unguarded, even when the task avoids its obstacles
    c.reproduction.obstacles.clear();
    c.reproduction.pace.enabled = false;  // the replica's published figures were run without the pace limits
    if (type == ModelType::PositionRecursion) c.reproduction.dt.reset();  // it steps at its training period
    c.paper = paper;
    out.push_back(std::move(c));
    return &out.back();
  };
  // Paper section 3.2: formalism at sigma = 300, C = 16; sigma at C = 16; C at sigma = 300 (all the DS).
  add("position", "formalism: position recursion (eq. 1)", ModelType::PositionRecursion, 300, 16, {0.22, 0.20});
  add("ds2", "formalism: second-order DS (eq. 2, 7, 8); also sigma = 300 and C = 16", ModelType::SecondOrderDs, 300, 16,
      {0.94, 0.94});
  add("ds1", "formalism: first-order DS (the field's standard; not in the paper)", ModelType::FirstOrderDs, 300, 16,
      {});
  add("ds2-sigma210", "sigma = 210 at C = 16", ModelType::SecondOrderDs, 210, 16, {0.90, 0.26});
  add("ds2-sigma1166", "sigma = 1166 at C = 16", ModelType::SecondOrderDs, 1166, 16, {1.00, 0.08});
  add("ds2-C0.2", "C = 0.2 at sigma = 300", ModelType::SecondOrderDs, 300, 0.2, {0.92, 0.16});
  add("ds2-C50", "C = 50 at sigma = 300", ModelType::SecondOrderDs, 300, 50, {0.94, 0.52});
  auto* novf = add("ds2-no-vf", "velocity field off (eq. 9-10 not applied)", ModelType::SecondOrderDs, 300, 16, {});
  novf->reproduction.velocity_field.radius = 0;
  auto* posnovf =
      add("position-no-vf", "position recursion, velocity field off", ModelType::PositionRecursion, 300, 16, {});
  posnovf->reproduction.velocity_field.radius = 0;
  auto* soft = add("ds2-soft-start", "soft start: acceleration limited to the task's limit for the start window",
                   ModelType::SecondOrderDs, 300, 16, {});
  soft->reproduction.max_acceleration = task.limits.acceleration;
  soft->reproduction.acceleration_limit_duration = task.start_window;
  auto* axis = add("ds2-per-axis-vf", "velocity field read per axis (eq. 10 per coordinate)", ModelType::SecondOrderDs,
                   300, 16, {});
  axis->reproduction.velocity_field.mode = VelocityFieldMode::PerAxis;
  auto* smooth = add("ds2-smooth", "per-axis field and the acceleration limit over the whole run",
                     ModelType::SecondOrderDs, 300, 16, {});
  smooth->reproduction.velocity_field.mode = VelocityFieldMode::PerAxis;
  smooth->reproduction.max_acceleration = task.limits.acceleration;
  // The training rate (the demonstrations are recorded fast and downsampled for training): with C fixed, more
  // samples weaken the regularisation, and the position recursion's first step accelerates with v * f_s.
  for (double rate : {1.0, 5.0, 10.0}) {
    std::ostringstream name, about;
    name << "ds2-rate" << rate;
    about << "second-order DS trained at " << rate << " Hz";
    add(name.str(), about.str(), ModelType::SecondOrderDs, 300, 16, {})->training_rate = rate;
  }
  for (double rate : {5.0, 10.0}) {
    std::ostringstream name, about;
    name << "position-rate" << rate;
    about << "position recursion trained at " << rate << " Hz";
    add(name.str(), about.str(), ModelType::PositionRecursion, 300, 16, {})->training_rate = rate;
  }
  // Issue 16: the stable kinds avoiding the task's obstacles (moving ones moving), margin = the tool's radius
  // plus the task's safety margin, and unguarded beside them (what the modulation adds); sigma and C by each
  // kind's own rule (no per-task tuning).
  for (const std::string kind : {"stable-ds1", "stable-ds2"})
    for (const bool avoid : {false, true}) {
      ExperimentConfig c;
      c.name = avoid ? kind + "-avoid" : kind;
      c.about = kind + " (its own sigma, C rule), " +
                (avoid ? detail::cat("avoiding the obstacles by DS modulation, margin ", avoidance_margin(task))
                       : std::string("unguarded"));
      c.model = task.model;
      c.model.type = model_kind(kind).type;
      c.model_kind = kind;
      c.learn = task.learn;
      c.learn.sigma.reset();
      c.learn.C.reset();
      // As on the user's path (train_from_recording): V decays at the demonstrations' own rate, so that the
      // time to converge is bounded by a task's t_max (the library's 0.1 is the LASA protocol's).
      if (!c.learn.convergence_rate_factor) c.learn.convergence_rate_factor = 1.0;
      c.reproduction = task.reproduction;
      c.reproduction.modulation = {};
      c.reproduction.obstacles.clear();
      c.reproduction.pace.enabled = false;
      if (avoid) c.reproduction = avoiding(task, c.reproduction);
      // One stable-ds1 per draw serves all four (the same kind and settings; stable-ds2 is built around it).
      if (kind != "stable-ds1" || avoid) c.model_of = "stable-ds1";
      out.push_back(std::move(c));
    }
  return out;
}

}  // namespace lspbd
