// `lspbd simulate`: the task on the simulated 7-DOF arm (MuJoCo); the run and its files are lspbd/sim/run.hpp's.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/sim/run.hpp"
#include "lspbd/task/task.hpp"
#include "lspbd/task/view.hpp"

namespace lspbd::cli {
namespace {

struct SimArgs {
  std::string task, model, start, push, push_body = "tool", intruder, out, urdf, mjcf, figures = "auto", on_contact,
                                        resume, intruder_region = "lower_arm";
  bool intruder_clamped = false;
  bool no_force_loop = false, sensor_noise = false, view = false, no_avoid = false;
  unsigned noise_seed = 1;
  std::optional<double> t_max;
};

sim::Intruder parse_intruder(const std::string& text) {
  const auto p = parse_numbers(text, "--intruder");
  if ((p.size() != 8 && p.size() != 9) || !(p[1] > 0))
    throw InvalidArgument(
        "--intruder needs t0,duration,from_x,from_y,from_z,to_x,to_y,to_z[,radius] (s, s > 0, task frame)");
  sim::Intruder in;
  in.t0 = p[0];
  in.duration = p[1];
  in.from = Eigen::Vector3d(p[2], p[3], p[4]);
  in.to = Eigen::Vector3d(p[5], p[6], p[7]);
  if (p.size() == 9) in.radius = p[8];
  if (!(in.radius > 0)) throw InvalidArgument("--intruder: the radius must be > 0");
  return in;
}

void run_sim(const SimArgs& a) {
  check_figures_mode(a.figures);
  OutputStage::check_folder(a.out);  // before the simulation: a bad target costs nothing
  const Task task = load_task(a.task);
  const auto model = load_motion_model(a.model);
  if (model->type() == ModelType::PositionRecursion)
    throw InvalidArgument(a.model +
                          ": a position-recursion model (eq. 1) steps only at its training sampling period (" +
                          std::to_string(model->recursion_step()) +
                          " s), so it cannot drive the arm's 1 ms control cycle; simulate needs a DS model: train "
                          "one with `lspbd train --model-type ds2` (or ds1)");
  const robot::Arm arm = sim::load_arm(a.urdf);
  sim::SimOptions o;
  if (!a.mjcf.empty()) o.mjcf = a.mjcf;
  if (a.t_max && !(*a.t_max > 0 && *a.t_max <= sim::kMaxSimSeconds))
    throw InvalidArgument("--t-max: " + std::to_string(*a.t_max) + " s is not a duration from 0 to " +
                          std::to_string(sim::kMaxSimSeconds) + " s (leave it out for the task's reproduction t_max)");
  o.t_max = a.t_max.value_or(0.0);
  o.control.force_loop = !a.no_force_loop;
  o.avoid = !a.no_avoid;
  // The contact reaction: --on-contact, else the task file's robot.on_contact, else compliant (docs/arm.md).
  if (!a.on_contact.empty())
    o.control.contact.on_contact = robot::on_contact_from_string(a.on_contact, "--on-contact");
  else if (!task.on_contact.empty())
    o.control.contact.on_contact = robot::on_contact_from_string(task.on_contact, a.task + ": robot.on_contact");
  // Where the motion carries on after a reaction: --resume, else robot.resume, else auto.
  if (!a.resume.empty())
    o.control.contact.resume = robot::resume_from_string(a.resume, "--resume");
  else if (!task.resume.empty())
    o.control.contact.resume = robot::resume_from_string(task.resume, a.task + ": robot.resume");
  o.noise.on = a.sensor_noise;
  o.noise.seed = a.noise_seed;
  if (!a.start.empty()) {
    const auto s = parse_numbers(a.start, "--start");
    if (s.size() != 3) throw InvalidArgument("--start needs 3 numbers (x', y', z' of the task frame)");
    o.start = Eigen::Vector3d(s[0], s[1], s[2]);
  }
  if (!a.push.empty() && !a.intruder.empty()) throw InvalidArgument("--push and --intruder: give one of them");
  if (!a.push.empty()) {
    const auto p = parse_numbers(a.push, "--push");
    if (p.size() != 5 || !(p[0] >= 0) || !(p[1] > 0))
      throw InvalidArgument("--push needs t0,duration,fx,fy,fz (s >= 0, s > 0, N in the base frame)");
    if (!(Eigen::Vector3d(p[2], p[3], p[4]).norm() <= sim::kMaxPushForce))
      throw InvalidArgument("--push: a force of " + std::to_string(Eigen::Vector3d(p[2], p[3], p[4]).norm()) +
                            " N is more than the limit of " + std::to_string(sim::kMaxPushForce) + " N");
    o.push = sim::Push{p[0], p[1], Eigen::Vector3d(p[2], p[3], p[4]), a.push_body};
  }
  if (!a.intruder.empty()) {
    o.intruder = parse_intruder(a.intruder);
    if (a.intruder_region != "rigid") (void)sim::body_region(a.intruder_region);  // names the regions if unknown
    o.intruder->region = a.intruder_region;
    o.intruder->clamped = a.intruder_clamped;
  }
  if (a.view) (void)viewer_bundle();  // before the simulation: a missing script costs nothing
  o.record_perception = a.view;       // what the cameras saw, for the page
  const sim::SimRun run = sim::simulate_run(arm, *model, task, o);
  std::vector<std::pair<std::string, std::string>> extra;
  if (a.view) {  // the run's page, staged with its files
    nlohmann::json scene = task_scene(task);
    scene["title"] = task.name + ": simulation";
    const std::filesystem::path urdf = a.urdf.empty() ? default_urdf() : std::filesystem::path(a.urdf);
    add_simulation_log(scene, run.result.log, arm.limits().names, task, ViewArm{urdf});
    if (o.intruder) add_intruder_log(scene, run.result.log, o.intruder->radius);
    add_perception_log(scene, task, run.result.perception);
    scene["note"] = "status " + run.result.metrics.status;
    extra.emplace_back("view.html",
                       view_page(view_document(nlohmann::json::array({scene})), "lspbd simulate: " + task.name));
  }
  sim::write_run(run, arm, task, a.task, a.out, extra);
  std::cout << sim::run_summary(run, arm, a.out);
  if (a.view) std::cout << "view: " << (std::filesystem::path(a.out) / "view.html").string() << "\n";
  make_figures(a.figures, "simulate", a.out);
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto s = std::make_shared<SimArgs>();
  auto* sc = app.add_subcommand("simulate", "Run the task on the simulated 7-DOF arm (MuJoCo, 1 kHz loops)");
  set_example(sc,
              "lspbd simulate --task examples/paper_task.yaml --model model3.json --out out/sim   (model3.json: lspbd "
              "train --demos examples/paper_demos.csv -o model3.json)");
  sc->add_option("--task", s->task, "task file (YAML)")->required();
  sc->add_option("--model", s->model, "motion model file (lspbd train; a 3-D ds1 or ds2)")->required();
  sc->add_option("--start", s->start, "x',y',z' in the task frame (default: the first demonstration's start)");
  sc->add_option("--push", s->push, "t0,duration,fx,fy,fz: an external force on the tool (s, N, base frame)");
  sc->add_option(
      "--intruder", s->intruder,
      "t0,duration,from_x,from_y,from_z,to_x,to_y,to_z[,radius]: a sphere moving into the path (task frame)");
  sc->add_option("--intruder-region", s->intruder_region,
                 "the intruder's human body region (ISO/TS 15066 effective mass and stiffness): hand, lower_arm, "
                 "upper_arm, chest; or rigid (a kinematic sphere that does not yield)")
      ->capture_default_str();
  sc->add_flag("--intruder-clamped", s->intruder_clamped,
               "the body region is held on its path (backed by a fixed body), not driven by a spring");
  sc->add_option("--push-body", s->push_body, "the body the push acts on (link_1 ... link_7, tool)")
      ->capture_default_str();
  sc->add_flag("--no-force-loop", s->no_force_loop, "no wrist force loop");
  sc->add_flag("--no-avoid", s->no_avoid,
               "the model's own motion through the task's obstacles (by default it avoids them, unless the task says "
               "reproduction.avoid_obstacles: false)");
  sc->add_option("--on-contact", s->on_contact,
                 "stop, reflex, compliant or ignore: the reaction to a contact the joint-torque observer detects "
                 "(default: the task's robot.on_contact, else compliant)");
  sc->add_option("--resume", s->resume,
                 "auto, here, return or never: where the motion carries on after a contact reaction, from where "
                 "the arm is (here) or back where the contact was detected (return), or not at all (never: the arm "
                 "holds and the run ends stalled); auto: here for a stable model, else return (default: the "
                 "task's robot.resume, else auto)");
  sc->add_flag("--sensor-noise", s->sensor_noise, "noise on the joint sensors (position, velocity, torque)");
  sc->add_option("--noise-seed", s->noise_seed, "seed of the sensor noise")->capture_default_str();
  sc->add_option("--t-max", s->t_max, "simulated seconds at most (default: the task's reproduction t_max)");
  sc->add_option("--urdf", s->urdf, "the arm's URDF (default: models/iiwa14.urdf)");
  sc->add_option("--mjcf", s->mjcf, "the arm's MuJoCo model (default: models/iiwa14.xml)");
  sc->add_option("--out", s->out, "output directory: sim.csv, metrics.json, figures/")->required();
  sc->add_flag("--view", s->view, "also write view.html: the run in 3-D in a browser (lspbd view)");
  sc->add_option("--figures", s->figures, "auto (if matplotlib is there), on, off")->capture_default_str();
  sc->callback([s] { run_sim(*s); });
}

}  // namespace lspbd::cli
