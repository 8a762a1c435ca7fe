#include "lspbd/reproduce/reproduction.hpp"

#include "bindings.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::python {

void bind_reproduction(py::module_& m) {
  py::enum_<Status> status(m, "Status");
  status.value("Running", Status::Running)
      .value("Converged", Status::Converged)
      .value("Stalled", Status::Stalled)
      .value("Diverged", Status::Diverged)
      .value("Timeout", Status::Timeout)
      .value("Fault", Status::Fault);
  // str(status) is the CLI's and the result files' spelling ("converged").
  status.attr("__str__") =
      py::cpp_function([](Status s) { return std::string(to_string(s)); }, py::name("__str__"), py::is_method(status));
  py::enum_<Integrator>(m, "Integrator").value("Euler", Integrator::Euler).value("Rk4", Integrator::Rk4);
  py::enum_<Ds2Integration>(m, "Ds2Integration")
      .value("ModelVelocity", Ds2Integration::ModelVelocity)
      .value("StateVelocity", Ds2Integration::StateVelocity);

  py::class_<ModulationParams>(m, "ModulationParams",
                               "Obstacle avoidance by DS modulation (Khansari-Zadeh & Billard 2012, Huber 2019).")
      .def(py::init([](bool enabled, double margin, double reactivity, bool tail_effect) {
             return ModulationParams{enabled, margin, reactivity, tail_effect};
           }),
           py::arg("enabled") = true, py::arg("margin") = 0.0, py::arg("reactivity") = 1.0,
           py::arg("tail_effect") = false)
      .def_readwrite("enabled", &ModulationParams::enabled)
      .def_readwrite("margin", &ModulationParams::margin, "Tool radius + safety distance, units.")
      .def_readwrite("reactivity", &ModulationParams::reactivity, "rho > 0: eigenvalues 1 -/+ 1/Gamma^(1/rho).")
      .def_readwrite("tail_effect", &ModulationParams::tail_effect);
  py::class_<ModulationResult>(m, "ModulationResult")
      .def_readonly("gamma", &ModulationResult::gamma)
      .def_readonly("nearest", &ModulationResult::nearest)
      .def_readonly("inside", &ModulationResult::inside)
      .def_readonly("speed_limited", &ModulationResult::speed_limited);
  m.def(
      "modulate",
      [](const Eigen::Vector3d& x, Eigen::Vector3d v, const std::vector<Obstacle>& obstacles,
         const ModulationParams& params, double max_speed) {
        const ModulationResult r = modulate(x, v, obstacles, params, max_speed);
        return py::make_tuple(v, r);
      },
      py::arg("x"), py::arg("v"), py::arg("obstacles"), py::arg("params"), py::arg("max_speed") = 0.0,
      "The modulated velocity at x and what the modulation found: (v, ModulationResult).");
  m.def("modulation_matrix", &modulation_matrix, py::arg("x"), py::arg("obstacle"), py::arg("params"),
        py::arg("reference"), "M = E D E^-1 of one obstacle at x, built explicitly.");

  py::class_<PaceLimits>(m, "PaceLimits",
                         "The demonstrator's pace as default limits: speed_factor x the demos' peak speed, "
                         "acceleration_factor x their 99th-percentile acceleration (where max_speed / "
                         "max_acceleration are 0), the model's direction kept.")
      .def(py::init<>())
      .def_readwrite("enabled", &PaceLimits::enabled)
      .def_readwrite("speed_factor", &PaceLimits::speed_factor)
      .def_readwrite("acceleration_factor", &PaceLimits::acceleration_factor);

  py::class_<ReproductionOptions>(m, "ReproductionOptions", "Unset values take defaults from the model's demos.")
      .def(py::init([](std::optional<double> dt, std::optional<double> t_max, std::optional<double> tol, double velocity_field,
                       VelocityFieldMode mode, double time_scale, std::optional<Eigen::VectorXd> goal,
                       Integrator integrator, Ds2Integration ds2, double max_acceleration) {
             ReproductionOptions o;
             o.dt = dt;
             o.t_max = t_max;
             o.tol = tol;
             o.velocity_field.radius = velocity_field;
             o.velocity_field.mode = mode;
             o.time_scale = time_scale;
             o.goal = std::move(goal);
             o.integrator = integrator;
             o.ds2_integration = ds2;
             o.max_acceleration = max_acceleration;
             return o;
           }),
           py::arg("dt") = py::none(), py::arg("t_max") = py::none(), py::arg("tol") = py::none(),
           py::arg("velocity_field") = 0.0, py::arg("velocity_field_mode") = VelocityFieldMode::Radial,
           py::arg("time_scale") = 1.0, py::arg("goal") = py::none(), py::arg("integrator") = Integrator::Euler,
           py::arg("ds2_integration") = Ds2Integration::ModelVelocity, py::arg("max_acceleration") = 0.0)
      .def_readwrite("dt", &ReproductionOptions::dt)
      .def_readwrite("t_max", &ReproductionOptions::t_max)
      .def_readwrite("tol", &ReproductionOptions::tol)
      .def_readwrite("velocity_field", &ReproductionOptions::velocity_field)
      .def_readwrite("time_scale", &ReproductionOptions::time_scale)
      .def_readwrite("goal", &ReproductionOptions::goal)
      .def_readwrite("integrator", &ReproductionOptions::integrator)
      .def_readwrite("ds2_integration", &ReproductionOptions::ds2_integration)
      .def_readwrite("max_acceleration", &ReproductionOptions::max_acceleration)
      .def_readwrite("acceleration_limit_duration", &ReproductionOptions::acceleration_limit_duration)
      .def_readwrite("stall_speed", &ReproductionOptions::stall_speed)
      .def_readwrite("stall_time", &ReproductionOptions::stall_time)
      .def_readwrite("divergence_radius", &ReproductionOptions::divergence_radius)
      .def_readwrite("max_speed", &ReproductionOptions::max_speed)
      .def_readwrite("pace", &ReproductionOptions::pace)
      .def_readwrite("workspace_min", &ReproductionOptions::workspace_min)
      .def_readwrite("workspace_max", &ReproductionOptions::workspace_max)
      .def_readwrite("modulation", &ReproductionOptions::modulation)
      .def_readwrite("obstacles", &ReproductionOptions::obstacles, "Static obstacles, avoided with modulation on.");

  py::class_<Trajectory>(m, "Trajectory", "Row k is the state at t[k]; row 0 the start.")
      .def_readonly("t", &Trajectory::t)
      .def_readonly("x", &Trajectory::x)
      .def_readonly("xdot", &Trajectory::xdot)
      .def_readonly("xddot", &Trajectory::xddot);
  py::class_<Reproduction>(m, "Reproduction")
      .def_readonly("trajectory", &Reproduction::trajectory)
      .def_readonly("status", &Reproduction::status)
      .def_readonly("final_error", &Reproduction::final_error)
      .def_readonly("steps", &Reproduction::steps)
      .def_readonly("max_speed", &Reproduction::max_speed)
      .def_readonly("max_acceleration", &Reproduction::max_acceleration)
      .def_readonly("entered_velocity_field", &Reproduction::entered_velocity_field)
      .def_readonly("fault_reason", &Reproduction::fault_reason)
      .def_readonly("clearance", &Reproduction::clearance, "Smallest signed distance to the obstacles over the run.")
      .def_readonly("nearest_obstacle", &Reproduction::nearest_obstacle, "The obstacle of that smallest distance.")
      .def_readonly("clearance_time", &Reproduction::clearance_time, "s: when the distance was smallest.")
      .def_readonly("barrier_steps", &Reproduction::barrier_steps,
                    "Steps the obstacle barrier slid along an inflated surface or held (modulation on).");

  m.def(
      "reproduce_among",
      [](const MotionModel& model, const Eigen::VectorXd& start, const ReproductionOptions& options,
         const std::vector<Obstacle>& obstacles) {
        py::gil_scoped_release release;
        return reproduce_among(model, start, options, obstacles);
      },
      py::arg("model"), py::arg("start"), py::arg("options"), py::arg("obstacles"),
      "reproduce() among obstacles moving at constant velocity (the obstacle at t: centre + velocity * t).");
  m.def(
      "reproduce",
      [](const MotionModel& model, const Eigen::VectorXd& start, const ReproductionOptions& options) {
        py::gil_scoped_release release;
        return reproduce(model, start, options);
      },
      py::arg("model"), py::arg("start"), py::arg("options") = ReproductionOptions{},
      "Run a reproduction from `start` to its end (converged, stalled, diverged or timeout).");

  py::class_<GeneratorInput>(m, "GeneratorInput", "One cycle's input; empty arrays mean 'keep what you had'.")
      .def(py::init([](Eigen::VectorXd measured_position, Eigen::VectorXd goal, std::vector<Obstacle> obstacles) {
             return GeneratorInput{std::move(measured_position), std::move(goal), std::move(obstacles)};
           }),
           py::arg("measured_position") = Eigen::VectorXd(), py::arg("goal") = Eigen::VectorXd(),
           py::arg("obstacles") = std::vector<Obstacle>{})
      .def_readwrite("measured_position", &GeneratorInput::measured_position)
      .def_readwrite("goal", &GeneratorInput::goal)
      .def_readwrite("obstacles", &GeneratorInput::obstacles);
  py::class_<GeneratorOutput>(m, "GeneratorOutput", "One cycle's output; make it with MotionGenerator.make_output().")
      .def_readonly("position", &GeneratorOutput::position)
      .def_readonly("velocity", &GeneratorOutput::velocity)
      .def_readonly("acceleration", &GeneratorOutput::acceleration)
      .def_readonly("status", &GeneratorOutput::status)
      .def_readonly("time", &GeneratorOutput::time)
      .def_readonly("error", &GeneratorOutput::error)
      .def_readonly("in_velocity_field", &GeneratorOutput::in_velocity_field)
      .def_readonly("clearance", &GeneratorOutput::clearance)
      .def_readonly("nearest_obstacle", &GeneratorOutput::nearest_obstacle)
      .def_readonly("inside_obstacle", &GeneratorOutput::inside_obstacle)
      .def_property_readonly("barrier", [](const GeneratorOutput& o) { return std::string(to_string(o.barrier)); },
                             "What the obstacle barrier did to the step: clear, slid or held.")
      .def_property_readonly("input_error", [](const GeneratorOutput& o) { return std::string(o.input_error); })
      .def_property_readonly("fault_reason", [](const GeneratorOutput& o) { return std::string(o.fault_reason); });

  py::class_<MotionGenerator>(m, "MotionGenerator", "A streaming reproduction: reset(start), then step().")
      .def(py::init<const MotionModel&, const ReproductionOptions&>(), py::arg("model"),
           py::arg("options") = ReproductionOptions{}, py::keep_alive<1, 2>())
      .def("reset", py::overload_cast<const Eigen::Ref<const Eigen::VectorXd>&>(&MotionGenerator::reset),
           py::arg("start"))
      .def("reset",
           py::overload_cast<const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&>(
               &MotionGenerator::reset),
           py::arg("start"), py::arg("start_velocity"))
      .def("step", py::overload_cast<>(&MotionGenerator::step))
      .def(
          "step",
          [](MotionGenerator& g, const Eigen::VectorXd& measured) {
            if (measured.size() != g.model().dim())
              throw py::value_error("step: measured_position has shape (" + std::to_string(measured.size()) +
                                    ",), expected (" + std::to_string(g.model().dim()) +
                                    ",): one entry per dimension of the model");
            return g.step(measured);
          },
          py::arg("measured_position"))
      .def("make_output", &MotionGenerator::make_output, "An output sized for this generator's model.")
      .def("step", py::overload_cast<const GeneratorInput&, GeneratorOutput&>(&MotionGenerator::step), py::arg("input"),
           py::arg("output"),
           "One cycle: this cycle's measured position, goal and obstacles in; reference and status out.")
      .def(
          "set_goal",
          [](MotionGenerator& g, const Eigen::VectorXd& goal) {
            if (const std::string why = g.set_goal(goal); !why.empty()) throw InvalidArgument("set_goal: " + why);
          },
          py::arg("goal"),
          "A new goal from the next step on (a converged motion restarts toward it). Raises InvalidArgument "
          "(keeping the goal) for a wrong size, a NaN or a goal outside the workspace box.")
      .def("set_obstacles", &MotionGenerator::set_obstacles, py::arg("obstacles"),
           "The obstacles avoided (with options.modulation on) from the next step on, e.g. moved ones.")
      .def_property_readonly("goal", &MotionGenerator::goal)
      .def_property_readonly("status", &MotionGenerator::status)
      .def_property_readonly("time", &MotionGenerator::time)
      .def_property_readonly("steps", &MotionGenerator::steps)
      .def_property_readonly("position", &MotionGenerator::position)
      .def_property_readonly("velocity", &MotionGenerator::velocity)
      .def_property_readonly("acceleration", &MotionGenerator::acceleration)
      .def_property_readonly("error", &MotionGenerator::error)
      .def_property_readonly("fault_reason", &MotionGenerator::fault_reason)
      .def_property_readonly("start_clamped", &MotionGenerator::start_clamped)
      .def_property_readonly("modulation", &MotionGenerator::modulation);
}

}  // namespace lspbd::python
