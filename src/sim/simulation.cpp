#include "lspbd/sim/simulation.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/detail/files.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/task/sensors.hpp"
#include "lspbd/task/task.hpp"
#include "sim/human_contact.hpp"
#include "sim/sim_camera.hpp"

namespace lspbd::sim {
using detail::cat;
using Eigen::Vector3d;
using Eigen::VectorXd;

std::filesystem::path default_models_dir() {
  if (const char* env = std::getenv("LSPBD_MODELS_DIR"); env && *env) return env;
  return LSPBD_MODELS_DIR;
}

namespace {
// ISO/TS 15066:2016 Annex A as secondary sources give it (docs/arm.md): effective masses (Table A.3), effective
// spring constants (Table A.2, N/mm there) and quasi-static force limits (Table A.2).
const std::vector<BodyRegion>& regions() {
  static const std::vector<BodyRegion> r = {{"hand", 0.6, 75e3, 140},
                                            {"lower_arm", 2.0, 40e3, 160},
                                            {"upper_arm", 3.0, 30e3, 150},
                                            {"chest", 40.0, 25e3, 140}};
  return r;
}
}  // namespace

std::vector<std::string> body_region_names() {
  std::vector<std::string> names;
  for (const BodyRegion& b : regions()) names.push_back(b.name);
  return names;
}

const BodyRegion& body_region(const std::string& name) {
  for (const BodyRegion& b : regions())
    if (b.name == name) return b;
  std::string list;
  for (const BodyRegion& b : regions()) list += b.name + ", ";
  throw InvalidArgument(cat("intruder: no body region '", name, "'; give one of ", list,
                            "or rigid (a kinematic body of infinite mass and stiffness)"));
}

double transient_peak_force(double v, double k, double m1, double m2) noexcept {
  const double mu = std::isinf(m2) ? m1 : m1 * m2 / (m1 + m2);
  return std::abs(v) * std::sqrt(k * mu);
}

robot::TaskFrame task_frame(const Task& task, double unit) {
  robot::TaskFrame f;
  f.pose = task.X_BG;
  f.pose.translation() *= unit;  // the task file gives it in task units
  f.unit = unit;
  return f;
}

Eigen::Matrix3d tool_down() noexcept {
  Eigen::Matrix3d R;
  R << -1, 0, 0, 0, 1, 0, 0, 0, -1;  // a half turn about y: the tool's z points down
  return R;
}

Eigen::VectorXd preferred_posture(const robot::Arm& arm) {
  // Elbow up, tool down: the pitch joints (2, 4 about -y, 6) sum to a half turn; the tip is about 0.6 m out.
  VectorXd q = VectorXd::Zero(arm.dof());
  if (arm.dof() == 7) q << 0, 0.6, 0, -1.4, 0, M_PI - 2.0, 0;
  return q;
}

robot::IkResult tool_down_ik(const robot::Arm& arm, const Vector3d& p, const std::optional<VectorXd>& seed,
                             const robot::IkOptions& options) {
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = p;
  target.linear() = tool_down();
  if (seed) return arm.inverse(target, *seed, options);
  VectorXd s = preferred_posture(arm);
  if (arm.dof() == 7) s(0) = std::atan2(p.y(), p.x());  // turned toward the target
  return arm.inverse(target, s, options);
}

Eigen::VectorXd start_configuration(const robot::Arm& arm, const robot::TaskFrame& frame, const Vector3d& start) {
  const Vector3d p = frame.to_base(start);
  robot::IkOptions o;
  o.restarts = 40;
  const robot::IkResult r = tool_down_ik(arm, p, std::nullopt, o);
  if (r.ok) return r.q;
  const auto list = [](const Vector3d& v) { return cat(v.x(), ", ", v.y(), ", ", v.z()); };
  // The pose may be reached, but only beyond a joint's limits (then a distance of 1e-13 mm would say nothing).
  const robot::JointLimits& lim = arm.limits();
  std::string joints;
  for (Eigen::Index j = 0; j < r.q.size(); ++j) {
    const double deg = 180 / M_PI, q = r.q(j), lo = lim.lower(j), hi = lim.upper(j);
    if (q < lo || q > hi)
      joints += cat(joints.empty() ? "" : "; ", lim.names[static_cast<size_t>(j)], " would be at ", q * deg,
                    " deg, its limits are ", lo * deg, " to ", hi * deg, " deg");
  }
  if (r.position_error <= o.position_tolerance && r.orientation_error <= o.orientation_tolerance && !joints.empty())
    throw InvalidArgument(cat("start (", list(start), ") of the task frame, (", list(p),
                              ") m in the base frame, is out of the arm's reach with the tool pointing down: the arm "
                              "reaches it only beyond its joint limits (",
                              joints, "); give a --start closer to the demonstrations' starts"));
  throw InvalidArgument(cat("start (", list(start), ") of the task frame, (", list(p),
                            ") m in the base frame, is out of the arm's reach with the tool pointing down: the nearest "
                            "pose misses it by ",
                            1000 * r.position_error, " mm and ", r.orientation_error * 180 / M_PI,
                            " deg; give a --start closer to the demonstrations' starts"));
}

namespace {

std::string vec(const Vector3d& v) {
  std::ostringstream s;
  s.precision(10);
  s << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// MuJoCo reports through global handlers, and by default writes MUJOCO_LOG.TXT into the working directory
// (and exits on an error). While a guard lives, warnings are collected for the run's metrics and an error
// throws (MuJoCo's own Python bindings throw from the error handler too).
std::mutex mujoco_mutex;
std::vector<std::string>* mujoco_warnings = nullptr;
void on_mujoco_warning(const char* msg) {
  if (mujoco_warnings && mujoco_warnings->size() < 100) mujoco_warnings->emplace_back(msg);
}
void on_mujoco_error(const char* msg) { throw NumericalError(cat("MuJoCo: ", msg)); }

class MujocoMessages {
 public:
  explicit MujocoMessages(std::vector<std::string>& into) : lock_(mujoco_mutex) {
    mujoco_warnings = &into;
    warning_ = mju_user_warning, error_ = mju_user_error;
    mju_user_warning = on_mujoco_warning;
    mju_user_error = on_mujoco_error;
  }
  ~MujocoMessages() {
    mju_user_warning = warning_, mju_user_error = error_;
    mujoco_warnings = nullptr;
  }
  MujocoMessages(const MujocoMessages&) = delete;
  MujocoMessages& operator=(const MujocoMessages&) = delete;

 private:
  std::lock_guard<std::mutex> lock_;
  void (*warning_)(const char*) = nullptr;
  void (*error_)(const char*) = nullptr;
};

ModelPtr load_xml_text(const std::string& xml, const std::string& where) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "lspbd_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw InputError(cat(where, ": MuJoCo could not take the scene into memory"));
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1000] = "";
  ModelPtr m(mj_loadXML(name, vfs.get(), error, sizeof error));
  mj_deleteVFS(vfs.get());
  if (!m) throw InputError(cat(where, ": MuJoCo cannot load the model: ", error));
  return m;
}

// A contact's force: MuJoCo's contact normal force, or the push's (a push is no MuJoCo contact).
double pushing_force_of(double push_norm, bool pushed, double contact) {
  return pushed ? std::max(push_norm, contact) : contact;
}

// The drive's speed guard (simulate()): where it starts, as a share of a joint's speed limit (the free motion
// of the scenario set stays under 30 %), and the share of the excess speed it takes out per step.
constexpr double kSpeedGuardStart = 0.8, kSpeedGuardRate = 0.5;

// Joint speed below which the arm counts as at rest for the sensor's zeroing, rad/s.
constexpr double kRestSpeed = 1e-3;

// Whether any arm geom (contype 1) touches the scene now.
bool arm_touches(const mjModel* m, const mjData* d) {
  for (int c = 0; c < d->ncon; ++c)
    if (m->geom_contype[d->contact[c].geom1] || m->geom_contype[d->contact[c].geom2]) return true;
  return false;
}

int id_of(const mjModel* m, int type, const std::string& name, const std::string& where) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw InputError(cat(where, ": the MuJoCo model has no ", name));
  return id;
}

}  // namespace

std::string scene_xml(const std::filesystem::path& arm_mjcf, const Task& task, const robot::TaskFrame& frame,
                      const std::optional<Intruder>& intruder) {
  detail::check_input_file(arm_mjcf);
  std::string xml = read_file(arm_mjcf);
  const std::string marker = "<!-- lspbd:scene -->";
  const auto at = xml.find(marker);
  if (at == std::string::npos)
    throw InputError(cat(arm_mjcf.string(), ": no '", marker, "' marker in the worldbody, where the scene goes"));
  std::ostringstream s;
  s.precision(10);
  const Eigen::Matrix3d R = frame.pose.linear();
  for (const auto& o : task.obstacles) {
    const std::string name = "obstacle_" + o.name;
    // A moving obstacle is a mocap body at its centre, moved every step (simulate()); its geom sits at the body.
    const bool moving = !o.velocity.isZero();
    const Vector3d centre = frame.to_base(reference_point(o));
    auto pos = [&](const Vector3d& c) { return moving ? std::string("0 0 0") : vec(frame.to_base(c)); };
    if (moving) s << "<body name=\"" << name << "\" mocap=\"true\" pos=\"" << vec(centre) << "\">";
    if (const auto* c = std::get_if<Cylinder>(&o.shape)) {
      s << "<geom name=\"" << name << "\" class=\"scene\" type=\"cylinder\" size=\"" << frame.unit * c->radius << " "
        << frame.unit * c->height / 2 << "\" pos=\"" << pos(c->center) << "\" zaxis=\"" << vec(R * c->axis.normalized())
        << "\"/>\n";
    } else if (const auto* b = std::get_if<Cuboid>(&o.shape)) {
      const Eigen::Quaterniond q(R * b->rotation);
      s << "<geom name=\"" << name << "\" class=\"scene\" type=\"box\" size=\"" << vec(frame.unit * b->size / 2)
        << "\" pos=\"" << pos(b->center) << "\" quat=\"" << q.w() << " " << q.x() << " " << q.y() << " " << q.z()
        << "\"/>\n";
    } else if (const auto* p = std::get_if<Sphere>(&o.shape)) {
      s << "<geom name=\"" << name << "\" class=\"scene\" type=\"sphere\" size=\"" << frame.unit * p->radius
        << "\" pos=\"" << pos(p->center) << "\"/>\n";
    }
    if (moving) s << "</body>\n";
  }
  // The intruder: a rigid kinematic sphere (MuJoCo's default contact), or a body region, whose geom takes the
  // contact's parameters (priority): frictionless (condim 1), its stiffness set by simulate() every step.
  std::string free_body;
  if (intruder) {
    const bool rigid = intruder->region == "rigid";
    const double mass = rigid ? 1.0 : body_region(intruder->region).mass;
    std::ostringstream g;
    g.precision(10);
    g << "<geom name=\"intruder\" class=\"scene\" type=\"sphere\" size=\"" << frame.unit * intruder->radius << "\"";
    if (!rigid) g << " mass=\"" << mass << "\" condim=\"1\" priority=\"1\"";
    g << " rgba=\"0.2 0.5 0.9 1\"/>";
    if (rigid || intruder->clamped)
      s << "<body name=\"intruder\" mocap=\"true\" pos=\"" << vec(frame.to_base(intruder->from)) << "\">" << g.str()
        << "</body>\n";
    else  // after the arm, so that the arm's joints stay the first in qpos and qvel
      free_body = cat("<body name=\"intruder\" pos=\"", vec(frame.to_base(intruder->from)),
                      "\"><joint name=\"intruder\" type=\"free\"/>", g.str(), "</body>\n");
  }
  xml.replace(at, marker.size(), s.str());
  if (!free_body.empty()) {
    const auto end = xml.rfind("</worldbody>");
    if (end == std::string::npos) throw InputError(cat(arm_mjcf.string(), ": no </worldbody>"));
    xml.insert(end, free_body);
  }
  return xml;
}

Eigen::Vector3d mjcf_site_position(const std::filesystem::path& mjcf, const VectorXd& q, const std::string& site) {
  detail::check_input_file(mjcf);
  std::vector<std::string> warnings;
  const MujocoMessages route(warnings);  // an error throws: MuJoCo's own handler would end the process
  const ModelPtr m = load_xml_text(read_file(mjcf), mjcf.string());
  DataPtr d(mj_makeData(m.get()));
  if (q.size() > m->nq) throw InvalidArgument(cat("MJCF: ", q.size(), " joint values for ", m->nq, " joints"));
  for (int i = 0; i < q.size(); ++i) d->qpos[i] = q(i);
  mj_kinematics(m.get(), d.get());
  const int s = id_of(m.get(), mjOBJ_SITE, site, mjcf.string());
  return {d->site_xpos[3 * s], d->site_xpos[3 * s + 1], d->site_xpos[3 * s + 2]};
}

static SimResult simulate_unchecked(const robot::Arm& arm, const MotionModel& model, const Task& task,
                                    const SimOptions& o);

SimResult simulate(const robot::Arm& arm, const MotionModel& model, const Task& task, const SimOptions& o) {
  if (!(std::isfinite(o.t_max) && o.t_max >= 0 && o.t_max <= kMaxSimSeconds))
    throw InvalidArgument(
        cat("simulation: t_max must be 0 (the task's) or a duration from 0 to ", kMaxSimSeconds, " s, got ", o.t_max));
  if (o.push && !(o.push->force.allFinite() && o.push->force.norm() <= kMaxPushForce && std::isfinite(o.push->t0) &&
                  o.push->t0 >= 0 && std::isfinite(o.push->duration) && o.push->duration > 0))
    throw InvalidArgument(cat("simulation: the push must start at t0 >= 0, last > 0 s and be at most ", kMaxPushForce,
                              " N, got t0 ", o.push->t0, " s, duration ", o.push->duration, " s, force ",
                              o.push->force.norm(), " N"));
  std::vector<std::string> warnings;
  const MujocoMessages route(warnings);
  SimResult result = simulate_unchecked(arm, model, task, o);
  result.metrics.mujoco_warnings = std::move(warnings);
  return result;
}

static SimResult simulate_unchecked(const robot::Arm& arm, const MotionModel& model, const Task& task,
                                    const SimOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const robot::TaskFrame frame = task_frame(task);
  const std::filesystem::path mjcf = o.mjcf.empty() ? default_models_dir() / "iiwa14.xml" : o.mjcf;
  const int n = arm.dof();
  Vector3d start;
  if (o.start) {
    start = *o.start;
  } else {
    const Demonstrations demos = recorded_demonstrations(task);
    start = demos.demos.at(0).x.row(0).transpose();
  }
  const VectorXd q0 = start_configuration(arm, frame, start);

  const bool region_intruder = o.intruder && o.intruder->region != "rigid";
  const BodyRegion* region = region_intruder ? &body_region(o.intruder->region) : nullptr;
  const bool free_intruder = region_intruder && !o.intruder->clamped;
  const ModelPtr m = load_xml_text(scene_xml(mjcf, task, frame, o.intruder), mjcf.string());
  DataPtr d(mj_makeData(m.get()));
  if (m->nq != n + (free_intruder ? 7 : 0) || m->nv != n + (free_intruder ? 6 : 0) || m->nu != n)
    throw InputError(cat(mjcf.string(), ": the MuJoCo model has ", m->nq, " joints and ", m->nu,
                         " motors; the URDF arm has ", n, " joints"));
  const double dt = m->opt.timestep;
  const int tool_body = id_of(m.get(), mjOBJ_BODY, "tool", mjcf.string());
  const int push_body = o.push ? id_of(m.get(), mjOBJ_BODY, o.push->body, mjcf.string()) : -1;
  const int flange = id_of(m.get(), mjOBJ_SITE, "flange", mjcf.string());
  const int tip_site = id_of(m.get(), mjOBJ_SITE, "tool_tip", mjcf.string());
  const int force_sensor = id_of(m.get(), mjOBJ_SENSOR, "wrist_force", mjcf.string());
  const int fadr = m->sensor_adr[force_sensor];
  const double tool_mass = m->body_subtreemass[tool_body];
  const int intruder_body = o.intruder ? id_of(m.get(), mjOBJ_BODY, "intruder", mjcf.string()) : -1;
  const int mocap = intruder_body >= 0 && !free_intruder ? m->body_mocapid[intruder_body] : -1;
  const int intruder_geom = region ? id_of(m.get(), mjOBJ_GEOM, "intruder", mjcf.string()) : -1;
  const int intruder_dof = free_intruder ? m->jnt_dofadr[m->body_jntadr[intruder_body]] : -1;
  // The region's contact stiffness needs the contact's reduced mass; until a contact gives it, the region's mass.
  double contact_mu = region ? region->mass : 0;
  std::vector<mjtNum> mu_scratch;
  std::vector<int> obstacle_mocap;  // per task obstacle: its mocap index when it moves, else -1
  bool any_moving = false;
  for (const auto& ob : task.obstacles) {
    const bool moving = !ob.velocity.isZero();
    any_moving = any_moving || moving;
    obstacle_mocap.push_back(moving ? m->body_mocapid[id_of(m.get(), mjOBJ_BODY, "obstacle_" + ob.name, mjcf.string())]
                                    : -1);
  }

  VectorXd kp = o.kp, kd = o.kd;
  if (kp.size() == 0) {
    kp.resize(n);
    kd.resize(n);
    const double kp7[] = {2000, 2000, 1200, 1200, 400, 150, 60};
    const double kd7[] = {120, 120, 60, 60, 12, 4, 1.5};
    for (int j = 0; j < n; ++j) kp(j) = kp7[std::min(j, 6)], kd(j) = kd7[std::min(j, 6)];
  }
  if (kp.size() != n || kd.size() != n) throw InvalidArgument(cat("simulation: ", n, " PD gains are needed"));

  if (model.dim() != 3)  // before the task's 3-D options meet it
    throw InvalidArgument(
        cat("simulation: the motion model has ", model.dim(), " dimensions; the arm's tool moves in 3"));
  ReproductionOptions ro = o.avoid ? task_reproduction(task) : task.reproduction;
  ro.dt = dt;
  const double t_run = o.t_max > 0 ? o.t_max : resolve(model, ro).t_max;
  ro.t_max = t_run;
  robot::ControllerParams cp = o.control;
  robot::ObserverParams& est = cp.contact.estimator;
  // The drives' rotor inertia and viscous friction, which the URDF does not carry: identified on a real arm,
  // here the MJCF's own.
  if (est.armature.size() == 0) est.armature = Eigen::Map<const VectorXd>(m->dof_armature, n);
  if (est.viscous.size() == 0) est.viscous = Eigen::Map<const VectorXd>(m->dof_damping, n);
  // The links' capsules as the scene models the arm: each link's own radius (its "<link>_geom" capsule).
  if (cp.links.radii.empty()) {
    for (int j = 0; j < n; ++j) {
      const int g = mj_name2id(m.get(), mjOBJ_GEOM, (arm.joint_link(j) + "_geom").c_str());
      cp.links.radii.push_back(g >= 0 && m->geom_type[g] == mjGEOM_CAPSULE ? m->geom_size[3 * g] : cp.links.radius);
    }
  }
  // The DS converges 10% inside the task's tolerance: the tool trails its reference by the tracking error
  // (under 0.1 mm, test), and the run has reached the goal only when the tool is within the task's tolerance.
  ReproductionOptions ro_ctrl = ro;
  ro_ctrl.tol = 0.9 * default_tol(model, ro);
  robot::ArmController ctrl(arm, model, ro_ctrl, frame, cp, preferred_posture(arm), tool_down());
  const bool observing = cp.contact.observer;
  std::mt19937_64 rng(o.noise.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noisy = [&](double sigma) { return o.noise.on ? sigma * gauss(rng) : 0.0; };

  for (int j = 0; j < n; ++j) d->qpos[j] = q0(j);
  mj_forward(m.get(), d.get());
  // A body region that starts inside the arm would start with its spring compressed by the overlap (40 N/mm
  // on the lower arm): a blow of the setup's making, not a contact.
  for (int c = 0; region && c < d->ncon; ++c)
    if ((d->contact[c].geom1 == intruder_geom || d->contact[c].geom2 == intruder_geom) && d->contact[c].dist < -1e-3)
      throw InvalidArgument(cat("intruder: the ", o.intruder->region, " starts ", -1000 * d->contact[c].dist,
                                " mm inside the arm at the start (its spring would start compressed); start it "
                                "outside the arm, or give the region rigid"));
  // A task obstacle the arm starts in: the run would begin in a collision nothing can avoid.
  for (int c = 0; c < d->ncon; ++c)
    for (const int g : {d->contact[c].geom1, d->contact[c].geom2}) {
      const char* name = mj_id2name(m.get(), mjOBJ_GEOM, g);
      const int other = g == d->contact[c].geom1 ? d->contact[c].geom2 : d->contact[c].geom1;
      if (name && std::string_view(name).rfind("obstacle_", 0) == 0 && m->geom_contype[other] &&
          d->contact[c].dist < -1e-3) {
        const char* arm_geom = mj_id2name(m.get(), mjOBJ_GEOM, other);
        throw InvalidArgument(cat("obstacle '", name + 9, "' overlaps the arm (", arm_geom ? arm_geom : "?", ") by ",
                                  -1000 * d->contact[c].dist,
                                  " mm at the start: move the obstacle or the start (--start)"));
      }
    }

  // The offline reproduction from the same start: what an ideal arm would execute, to compare against.
  const Reproduction offline =
      ro.modulation.enabled ? reproduce_task(task, model, start, ro) : reproduce(model, start, ro);
  std::vector<Obstacle> obstacles_now;  // the task's obstacles at the motion's time (moving ones moved)
  std::vector<Obstacle> known_now;      // what the controller is given: the known ones, and those it sees
  camera::SimCameras cameras(task, frame, o.camera_seed, o.record_perception);
  const bool sensing = !cameras.empty();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::kMaxJoints + 1> origins;
  std::vector<Vector3d> executed;  // the tool every 10 ms, task frame
  VectorXd q(n), qd(n), q_hold = q0, qd_zero = VectorXd::Zero(n), tau_applied = VectorXd::Zero(n), tau_meas(n);
  std::vector<std::string> names = {"t"};
  for (int j = 0; j < n; ++j) names.push_back("q" + std::to_string(j + 1));
  for (int j = 0; j < n; ++j) names.push_back("qd" + std::to_string(j + 1));
  for (const char* k : {"ref_x", "ref_y", "ref_z", "tool_x", "tool_y", "tool_z", "f_x", "f_y", "f_z", "contact",
                        "detected", "residual"})
    names.push_back(k);
  // With an intruder: where its body actually is (task frame), after the columns of runs without one, so that
  // readers of the older columns read on. A body region yields: it is not on its planned path.
  if (o.intruder)
    for (const char* k : {"intruder_x", "intruder_y", "intruder_z"}) names.push_back(k);
  std::vector<Eigen::RowVectorXd> rows;
  SimMetrics mt;
  mt.joint_limit_margin = INFINITY;
  mt.joint_speed_margin = INFINITY;
  mt.limit_clamps_per_joint.assign(static_cast<size_t>(n), 0);
  for (int j = 0; j < n; ++j) mt.link_clearance.emplace_back(arm.joint_link(j), INFINITY);
  Vector3d f_bias = Vector3d::Zero();  // the sensor zeroed at rest (the tool's weight, orientation locked)
  int bias_samples = 0;
  double track_sq = 0;
  long track_n = 0;
  const int settle_steps = static_cast<int>(std::round(o.settle / dt));
  const long max_steps = settle_steps + static_cast<long>(std::ceil(t_run / dt)) + 1;
  Status status = Status::Running;
  std::set<std::string> touching;  // "arm geom with scene geom" pairs that made contact
  // Contact episodes: physical (MuJoCo's contact forces, or the push), with the observer's detection.
  // A gap shorter than kMergeGap joins two touches into one contact.
  constexpr double kMergeGap = 0.05;
  bool detected_now = false, reacting_now = false, force_active_now = false, detected_before = false;
  int open = -1;
  std::vector<std::set<std::string>> touched;
  const robot::MomentumObserver* obs = ctrl.observer();
  mt.on_contact = observing ? robot::to_string(cp.contact.on_contact) : "ignore";
  mt.resume = ctrl.stops_after_contact() ? "never" : ctrl.returns_after_contact() ? "return" : "here";
  const auto track_contact = [&](double tm, bool physical, const std::string& pushed,
                                 const std::set<std::string>& geoms, double force, bool detected, bool reacting,
                                 const VectorXd& q_now) {
    if (physical) {
      if (open < 0) {
        if (!mt.contacts.empty() && tm - mt.contacts.back().end < kMergeGap) {
          open = static_cast<int>(mt.contacts.size()) - 1;
        } else {
          mt.contacts.emplace_back();
          mt.contacts.back().start = tm;
          touched.emplace_back();
          open = static_cast<int>(mt.contacts.size()) - 1;
        }
      }
      ContactEvent& e = mt.contacts[static_cast<size_t>(open)];
      e.end = tm;
      e.peak_force =
          std::max(e.peak_force, pushing_force_of(o.push ? o.push->force.norm() : 0.0, !pushed.empty(), force));
      touched[static_cast<size_t>(open)].insert(geoms.begin(), geoms.end());
      if (!pushed.empty()) touched[static_cast<size_t>(open)].insert(pushed + " (push)");
    } else {
      open = -1;
    }
    // The contact a detection belongs to: the open one, or one that ended moments ago.
    ContactEvent* e = nullptr;
    if (!mt.contacts.empty() && tm - mt.contacts.back().end < 2 * kMergeGap) e = &mt.contacts.back();
    if (detected && !detected_before) {
      if (!e)
        ++mt.false_detections;
      else if (e->detected < 0)
        e->detected = tm, e->detection_delay = tm - e->start;
    }
    if (detected && e && obs && obs->contact_joint() >= 0) {
      const robot::TouchedLink tl = obs->touched(q_now);
      e->link = arm.joint_link(tl.joint);
      e->link_alternative = tl.alternative >= 0 ? arm.joint_link(tl.alternative) : "";
      e->peak_force_estimate = std::max(e->peak_force_estimate, obs->contact_force(q_now).norm());
      if (reacting)
        e->reaction = mt.on_contact;
      else if (e->reaction.empty() || e->reaction == "none")
        e->reaction = force_active_now ? "force loop" : "none";
    }
    if (obs && !detected && !e)
      mt.observer_residual_max = std::max(mt.observer_residual_max, obs->residual().cwiseAbs().maxCoeff());
    detected_before = detected;
  };
  long step = 0;
  // After convergence the control keeps the converged reference for kFinalSettle s (the generator holds it):
  // the report measures the tool settled on it, not trailing it by the IK's lag (6 time constants of its gain).
  constexpr double kFinalSettle = 0.3;
  bool finished = false;
  long end_step = max_steps;
  for (; step < end_step; ++step) {
    const double t = step * dt;
    if (region) human_contact::set_region_contact(m.get(), intruder_geom, region->stiffness, contact_mu);
    mj_step1(m.get(), d.get());
    if (region) {  // the reduced mass of the deepest contact of the body region, for the next step's stiffness
      double deepest = INFINITY;
      for (int c = 0; c < d->ncon; ++c)
        if ((d->contact[c].geom1 == intruder_geom || d->contact[c].geom2 == intruder_geom) &&
            d->contact[c].dist < deepest) {
          const double mu = human_contact::contact_reduced_mass(m.get(), d.get(), c, mu_scratch);
          if (mu > 0) contact_mu = mu, deepest = d->contact[c].dist;
        }
    }
    // The joints as the arm's sensors give them (noise when on); the control uses only these.
    for (int j = 0; j < n; ++j) {
      q(j) = d->qpos[j] + noisy(o.noise.q), qd(j) = d->qvel[j] + noisy(o.noise.qd);
      tau_meas(j) = tau_applied(j) + noisy(o.noise.tau);
    }
    // The wrist sensor (computed in the previous step), in the base frame, zeroed.
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_site(d->site_xmat + 9 * flange);
    const Vector3d f_site(d->sensordata[fadr], d->sensordata[fadr + 1], d->sensordata[fadr + 2]);
    Vector3d F = Vector3d::Zero();
    if (step < settle_steps) {
      // Zeroing only at rest and without contact: a contact zeroed here would stay as a phantom force.
      if (step >= settle_steps / 2 && qd.norm() < kRestSpeed && !arm_touches(m.get(), d.get()))
        f_bias += f_site, ++bias_samples;
    } else {
      if (step == settle_steps) {
        // Too few clean samples (a contact during the settling): the model of the tool's weight instead. At
        // rest the parent carries the tool, m g upward, seen in the sensor's frame (the orientation is
        // locked, so it is constant).
        if (bias_samples * 4 < settle_steps) {
          f_bias = R_site.transpose() * (tool_mass * Vector3d(0, 0, 9.81));
          mt.sensor_zeroing = "tool weight model";
        } else {
          f_bias /= bias_samples;
          mt.sensor_zeroing = "at rest";
        }
        mt.sensor_bias = f_bias;
      }
      // MuJoCo's force sensor gives the force the tool receives from its parent; an external force on
      // the tool changes it by minus that force.
      F = -(R_site * (f_site - f_bias));
    }
    const VectorXd* qr = &q_hold;
    const VectorXd* qdr = &qd_zero;
    if (step == settle_steps) ctrl.reset(q, qd);
    const double tm = t - o.settle;  // motion time
    if (any_moving || sensing) {     // the obstacles now, for the controller (clearance, avoidance) and MuJoCo
      if (any_moving) obstacles_at(task.obstacles, std::max(tm, 0.0), obstacles_now);
      // The controller is given the known ones, and the unknown ones only as the cameras perceive them
      // (from the first step: the map fills while the arm settles).
      const std::vector<Obstacle>& truth = any_moving ? obstacles_now : task.obstacles;
      known_obstacles(task, truth, known_now);
      if (sensing) cameras.at(t, m.get(), d.get(), known_now);
      if (step >= settle_steps) ctrl.set_obstacles(known_now);
      for (size_t k = 0; any_moving && k < obstacles_now.size(); ++k)
        if (obstacle_mocap[k] >= 0) {
          const Vector3d p = frame.to_base(reference_point(obstacles_now[k]));
          for (int i = 0; i < 3; ++i) d->mocap_pos[3 * obstacle_mocap[k] + i] = p(i);
        }
    }
    if (step >= settle_steps) {
      const robot::ControlStep cs = observing ? ctrl.step(q, qd, tau_meas, F) : ctrl.step(q, F);
      if (!finished) status = cs.status;
      detected_now = cs.contact;
      reacting_now = cs.reacting;
      force_active_now = cs.force_active;
      mt.accel_clamps += cs.accel_clamped;
      mt.speed_clamps += cs.events.speed_clamped;
      mt.limit_clamps += cs.events.limit_clamped;
      mt.link_slowed_steps += cs.events.link_slowed;
      for (int j = 0; j < n; ++j)
        mt.limit_clamps_per_joint[static_cast<size_t>(j)] += (cs.events.limit_joints >> j) & 1u;
      // Each link's clearance from the true scene (the controller's own is from what it knows and sees).
      Eigen::Map<const VectorXd> q_true(d->qpos, n);
      arm.joint_origins(q_true, origins);
      for (const Obstacle& ob : any_moving ? obstacles_now : task.obstacles)
        for (int j = 0; j < n; ++j) {
          const double r = cp.links.radii[static_cast<size_t>(j)] / frame.unit;
          const double c =
              segment_distance(ob, frame.to_task(origins.col(j)), frame.to_task(origins.col(j + 1))).distance - r;
          double& best = mt.link_clearance[static_cast<size_t>(j)].second;
          best = std::min(best, c);
        }
      qr = &ctrl.q_ref();
      qdr = &ctrl.qdot_ref();
      if (status != Status::Running && !finished) {
        finished = true;
        end_step = status == Status::Converged ? step + 1 + static_cast<long>(std::round(kFinalSettle / dt)) : step + 1;
      }
    }
    for (int j = 0; j < n; ++j) {
      double tau = kp(j) * ((*qr)(j)-q(j)) + kd(j) * ((*qdr)(j)-qd(j)) + d->qfrc_bias[j];
      // The drive's speed guard: above kSpeedGuardStart of the joint's speed limit, damping injected against the
      // motion, so that neither the control nor a push drives the joint past its limit. The damping is the
      // joint's inertia (M_jj, with the rotor's) times kSpeedGuardRate: half the excess taken out per step, and
      // stable (below the explicit step's 2 M_jj / dt).
      const double v_guard = kSpeedGuardStart * arm.limits().velocity(j), excess = std::abs(qd(j)) - v_guard;
      if (excess > 0) tau -= std::copysign(kSpeedGuardRate / dt * d->qM[m->dof_Madr[j]] * excess, qd(j));
      d->ctrl[j] = std::clamp(tau, m->actuator_ctrlrange[2 * j], m->actuator_ctrlrange[2 * j + 1]);
    }
    const bool pushing = o.push && tm >= o.push->t0 && tm < o.push->t0 + o.push->duration;
    if (push_body >= 0)
      for (int k = 0; k < 6; ++k) d->xfrc_applied[6 * push_body + k] = pushing && k < 3 ? o.push->force(k) : 0.0;
    if (o.intruder) {
      const Intruder& in = *o.intruder;
      double s = 0, s_dot = 0;  // the path's parameter and its rate, 1/s
      if (tm > in.t0) s = std::min(1.0, (tm - in.t0) / in.duration), s_dot = s < 1 ? 1 / in.duration : 0;
      if (tm > in.t0 + in.duration + in.hold) {
        s = std::max(0.0, 1 - (tm - in.t0 - in.duration - in.hold) / in.duration);
        s_dot = s > 0 ? -1 / in.duration : 0;
      }
      const Vector3d p = frame.to_base(in.from + s * (in.to - in.from));
      if (mocap >= 0) {
        for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap + k] = p(k);
      } else {
        // The limb's drive: a critically damped spring to the path point, and its weight held.
        const Vector3d v_path = s_dot * (frame.to_base(in.to) - frame.to_base(in.from));
        const Vector3d x(d->xpos[3 * intruder_body], d->xpos[3 * intruder_body + 1], d->xpos[3 * intruder_body + 2]);
        const Vector3d v(d->qvel[intruder_dof], d->qvel[intruder_dof + 1], d->qvel[intruder_dof + 2]);
        const Vector3d g(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
        constexpr double w = kIntruderDriveOmega;
        const Vector3d f = region->mass * (w * w * (p - x) + 2 * w * (v_path - v) - g);
        for (int k = 0; k < 6; ++k) d->xfrc_applied[6 * intruder_body + k] = k < 3 ? f(k) : 0.0;
      }
    }
    mj_step2(m.get(), d.get());
    for (int j = 0; j < n; ++j) tau_applied(j) = d->qfrc_actuator[j];  // what the joint torque sensors see next

    // Contacts between the arm (contype 1) and the scene.
    double contact = 0;
    std::set<std::string> geoms_now;
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      const int g1 = con.geom1, g2 = con.geom2;
      const int arm_geom = m->geom_contype[g1] ? g1 : (m->geom_contype[g2] ? g2 : -1);
      if (arm_geom < 0) continue;
      mjtNum f6[6];
      mj_contactForce(m.get(), d.get(), c, f6);
      contact += std::abs(f6[0]);
      const int other = arm_geom == g1 ? g2 : g1;
      const char* a = mj_id2name(m.get(), mjOBJ_GEOM, arm_geom);
      const char* b = mj_id2name(m.get(), mjOBJ_GEOM, other);
      touching.insert(cat(a ? a : "?", " with ", b ? b : "?"));
      if (f6[0] != 0) geoms_now.insert(a ? a : "?");
    }
    if (step >= settle_steps)
      track_contact(tm, contact > 0 || pushing, pushing ? o.push->body : "", geoms_now, contact, detected_now,
                    reacting_now, q);
    mt.peak_contact_force = std::max(mt.peak_contact_force, contact);
    mt.peak_wrist_force = std::max(mt.peak_wrist_force, F.norm());
    for (int j = 0; j < n; ++j) {
      const double qq = d->qpos[j];
      mt.joint_limit_margin = std::min({mt.joint_limit_margin, qq - arm.limits().lower(j), arm.limits().upper(j) - qq});
      mt.joint_speed_margin = std::min(mt.joint_speed_margin, 1 - std::abs(d->qvel[j]) / arm.limits().velocity(j));
    }
    const Vector3d tool(d->site_xpos[3 * tip_site], d->site_xpos[3 * tip_site + 1], d->site_xpos[3 * tip_site + 2]);
    const Vector3d ref = step >= settle_steps ? ctrl.reference() : ctrl.measured();
    if (step > settle_steps) {
      if ((step - settle_steps) % 10 == 0) executed.push_back(frame.to_task(tool));
      // The tool's own clearance: its centre's distance to each obstacle where it is now, less its radius.
      const std::vector<Obstacle>& now = any_moving ? obstacles_now : task.obstacles;
      for (const Obstacle& ob : now)
        if (const double c = signed_distance(ob, frame.to_task(tool)) - task.tool_diameter / 2; c < mt.tool_clearance)
          mt.tool_clearance = c, mt.tool_clearance_obstacle = ob.name, mt.tool_clearance_time = tm;
      const double e = (ref - tool).norm() / frame.unit;
      mt.tracking_error_max = std::max(mt.tracking_error_max, e);
      track_sq += e * e;
      ++track_n;
    }
    if (step % std::max(o.record_every, 1) == 0 || step + 1 == end_step) {
      Eigen::RowVectorXd r(static_cast<Eigen::Index>(names.size()));
      r(0) = tm;
      for (int j = 0; j < n; ++j) r(1 + j) = d->qpos[j], r(1 + n + j) = d->qvel[j];
      r.segment(1 + 2 * n, 3) = frame.to_task(step >= settle_steps ? ref : tool).transpose();
      r.segment(4 + 2 * n, 3) = frame.to_task(tool).transpose();
      r.segment(7 + 2 * n, 3) = F.transpose();
      r(10 + 2 * n) = contact;
      r(11 + 2 * n) = detected_now;  // the observer's detection, and its largest |r_j| (N m)
      r(12 + 2 * n) = obs && step >= settle_steps ? obs->residual().cwiseAbs().maxCoeff() : 0.0;
      if (intruder_body >= 0) {  // as the tool: at this step's start (MuJoCo's kinematics of mj_step1)
        const Vector3d p(d->xpos[3 * intruder_body], d->xpos[3 * intruder_body + 1], d->xpos[3 * intruder_body + 2]);
        r.segment(13 + 2 * n, 3) = frame.to_task(p).transpose();
      }
      rows.push_back(r);
    }
  }
  SimResult res;
  res.log.names = names;
  res.log.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  for (size_t i = 0; i < rows.size(); ++i) res.log.values.row(static_cast<Eigen::Index>(i)) = rows[i];
  const Vector3d tool(d->site_xpos[3 * tip_site], d->site_xpos[3 * tip_site + 1], d->site_xpos[3 * tip_site + 2]);
  res.goal = ro.goal.value_or(model.goal());
  mt.final_error = (frame.to_task(tool) - res.goal).norm();
  mt.status = to_string(status);
  mt.goal = ro.goal.value_or(model.goal());
  mt.tolerance = resolve(model, ro).tol;
  // The tool, not the generator's state, decides: a phantom force can hold the DS converged away from it.
  mt.reached_goal = status == Status::Converged && mt.final_error <= mt.tolerance;
  // Path deviation: each executed point's distance to the planned polyline (every 10 ms of it).
  const Eigen::MatrixXd& plan = offline.trajectory.x;
  for (const Vector3d& p : executed) {
    double best = INFINITY;
    for (Eigen::Index k = 0; k + 10 < plan.rows() + 10; k += 10) {
      const Vector3d a = plan.row(k).transpose(),
                     b = plan.row(std::min<Eigen::Index>(k + 10, plan.rows() - 1)).transpose();
      const Vector3d ab = b - a;
      const double u = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (a + u * ab - p).norm());
    }
    mt.path_deviation = std::max(mt.path_deviation, best);
  }
  mt.tracking_error_rms = track_n ? std::sqrt(track_sq / static_cast<double>(track_n)) : 0.0;
  mt.links_in_contact.assign(touching.begin(), touching.end());
  for (size_t k = 0; k < mt.contacts.size(); ++k) {
    std::string list;
    for (const auto& g : touched[k]) list += (list.empty() ? "" : ", ") + g;
    mt.contacts[k].touched = list;
    if (mt.contacts[k].reaction.empty()) mt.contacts[k].reaction = "none";
  }
  for (const perception::CameraFeed& f : cameras.feeds()) {
    const perception::FeedStats fs = f.stats();
    mt.camera_frames += fs.frames;
    mt.most_perceived = std::max(mt.most_perceived, fs.most_obstacles);
    mt.perception_update_ms_max = std::max(mt.perception_update_ms_max, 1e3 * fs.update_seconds_max);
  }
  res.perception = perception::records_of(cameras.feeds(), o.settle);  // the cameras' clock starts with the settling
  mt.steps = static_cast<int>(step);
  mt.duration = step * dt - o.settle;
  mt.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.metrics = mt;
  return res;
}

}  // namespace lspbd::sim
