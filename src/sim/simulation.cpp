#include "lspbd/sim/simulation.hpp"

#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <vector>
#include <set>
#include <sstream>

#include "core/detail/files.hpp"
#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/task/task.hpp"

namespace lspbd::sim {
using detail::cat;
using Eigen::Vector3d;
using Eigen::VectorXd;

std::filesystem::path default_models_dir() {
  if (const char* env = std::getenv("LSPBD_MODELS_DIR"); env && *env) return env;
  return LSPBD_MODELS_DIR;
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
        << frame.unit * c->height / 2 << "\" pos=\"" << pos(c->center) << "\" zaxis=\""
        << vec(R * c->axis.normalized()) << "\"/>\n";
    } else if (const auto* b = std::get_if<Cuboid>(&o.shape)) {
      const Eigen::Quaterniond q(R * b->rotation);
      s << "<geom name=\"" << name << "\" class=\"scene\" type=\"box\" size=\"" << vec(frame.unit * b->size / 2)
        << "\" pos=\"" << pos(b->center) << "\" quat=\"" << q.w() << " " << q.x() << " " << q.y() << " "
        << q.z() << "\"/>\n";
    } else if (const auto* p = std::get_if<Sphere>(&o.shape)) {
      s << "<geom name=\"" << name << "\" class=\"scene\" type=\"sphere\" size=\"" << frame.unit * p->radius
        << "\" pos=\"" << pos(p->center) << "\"/>\n";
    }
    if (moving) s << "</body>\n";
  }
  if (intruder)
    s << "<body name=\"intruder\" mocap=\"true\" pos=\"" << vec(frame.to_base(intruder->from))
      << "\"><geom name=\"intruder\" class=\"scene\" type=\"sphere\" size=\"" << frame.unit * intruder->radius
      << "\" rgba=\"0.2 0.5 0.9 1\"/></body>\n";
  xml.replace(at, marker.size(), s.str());
  return xml;
}

Eigen::Vector3d mjcf_site_position(const std::filesystem::path& mjcf, const VectorXd& q, const std::string& site) {
  detail::check_input_file(mjcf);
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
    throw InvalidArgument(cat("simulation: t_max must be 0 (the task's) or a duration from 0 to ", kMaxSimSeconds,
                              " s, got ", o.t_max));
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

  const ModelPtr m = load_xml_text(scene_xml(mjcf, task, frame, o.intruder), mjcf.string());
  DataPtr d(mj_makeData(m.get()));
  if (m->nq != n || m->nv != n || m->nu != n)
    throw InputError(cat(mjcf.string(), ": the MuJoCo model has ", m->nq, " joints and ", m->nu,
                         " motors; the URDF arm has ", n, " joints"));
  const double dt = m->opt.timestep;
  const int tool_body = id_of(m.get(), mjOBJ_BODY, "tool", mjcf.string());
  const int flange = id_of(m.get(), mjOBJ_SITE, "flange", mjcf.string());
  const int tip_site = id_of(m.get(), mjOBJ_SITE, "tool_tip", mjcf.string());
  const int force_sensor = id_of(m.get(), mjOBJ_SENSOR, "wrist_force", mjcf.string());
  const int fadr = m->sensor_adr[force_sensor];
  const int intruder_body = o.intruder ? id_of(m.get(), mjOBJ_BODY, "intruder", mjcf.string()) : -1;
  const int mocap = intruder_body >= 0 ? m->body_mocapid[intruder_body] : -1;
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

  ReproductionOptions ro = task.reproduction;
  ro.dt = dt;
  const double t_run = o.t_max > 0 ? o.t_max : resolve(model, ro).t_max;
  ro.t_max = t_run;
  robot::ArmController ctrl(arm, model, ro, frame, o.control, preferred_posture(arm), tool_down());

  for (int j = 0; j < n; ++j) d->qpos[j] = q0(j);
  mj_forward(m.get(), d.get());

  // The offline reproduction from the same start: what an ideal arm would execute, to compare against.
  const Reproduction offline =
      ro.modulation.enabled ? reproduce_task(task, model, start, ro) : reproduce(model, start, ro);
  std::vector<Obstacle> obstacles_now;  // the task's obstacles at the motion's time (moving ones moved)
  std::vector<Vector3d> executed;  // the tool every 10 ms, task frame
  VectorXd q(n), qd(n), q_hold = q0, qd_zero = VectorXd::Zero(n);
  std::vector<std::string> names = {"t"};
  for (int j = 0; j < n; ++j) names.push_back("q" + std::to_string(j + 1));
  for (int j = 0; j < n; ++j) names.push_back("qd" + std::to_string(j + 1));
  for (const char* k : {"ref_x", "ref_y", "ref_z", "tool_x", "tool_y", "tool_z", "f_x", "f_y", "f_z", "contact"})
    names.push_back(k);
  std::vector<Eigen::RowVectorXd> rows;
  SimMetrics mt;
  mt.joint_limit_margin = INFINITY;
  mt.joint_speed_margin = INFINITY;
  mt.limit_clamps_per_joint.assign(static_cast<size_t>(n), 0);
  Vector3d f_bias = Vector3d::Zero();  // the sensor zeroed at rest (the tool's weight, orientation locked)
  int bias_samples = 0;
  double track_sq = 0;
  long track_n = 0;
  const int settle_steps = static_cast<int>(std::round(o.settle / dt));
  const long max_steps = settle_steps + static_cast<long>(std::ceil(t_run / dt)) + 1;
  Status status = Status::Running;
  std::set<std::string> touching;  // "arm geom with scene geom" pairs that made contact
  long step = 0;
  for (; step < max_steps && status == Status::Running; ++step) {
    const double t = step * dt;
    mj_step1(m.get(), d.get());
    for (int j = 0; j < n; ++j) q(j) = d->qpos[j], qd(j) = d->qvel[j];
    // The wrist sensor (computed in the previous step), in the base frame, zeroed.
    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_site(d->site_xmat + 9 * flange);
    const Vector3d f_site(d->sensordata[fadr], d->sensordata[fadr + 1], d->sensordata[fadr + 2]);
    Vector3d F = Vector3d::Zero();
    if (step < settle_steps) {
      if (step >= settle_steps / 2) f_bias += f_site, ++bias_samples;
    } else {
      // MuJoCo's force sensor gives the force the tool receives from its parent; an external force on
      // the tool changes it by minus that force.
      F = -(R_site * (f_site - f_bias / std::max(bias_samples, 1)));
    }
    const VectorXd* qr = &q_hold;
    const VectorXd* qdr = &qd_zero;
    if (step == settle_steps) ctrl.reset(q);
    const double tm = t - o.settle;  // motion time
    if (any_moving) {  // the obstacles where they are now, for the controller (clearance, avoidance) and MuJoCo
      obstacles_at(task.obstacles, std::max(tm, 0.0), obstacles_now);
      if (step >= settle_steps) ctrl.set_obstacles(obstacles_now);
      for (size_t k = 0; k < obstacles_now.size(); ++k)
        if (obstacle_mocap[k] >= 0) {
          const Vector3d p = frame.to_base(reference_point(obstacles_now[k]));
          for (int i = 0; i < 3; ++i) d->mocap_pos[3 * obstacle_mocap[k] + i] = p(i);
        }
    }
    if (step >= settle_steps) {
      const robot::ControlStep cs = ctrl.step(q, F);
      status = cs.status;
      mt.speed_clamps += cs.events.speed_clamped;
      mt.limit_clamps += cs.events.limit_clamped;
      for (int j = 0; j < n; ++j)
        mt.limit_clamps_per_joint[static_cast<size_t>(j)] += (cs.events.limit_joints >> j) & 1u;
      qr = &ctrl.q_ref();
      qdr = &ctrl.qdot_ref();
    }
    for (int j = 0; j < n; ++j) {
      const double tau = kp(j) * ((*qr)(j)-q(j)) + kd(j) * ((*qdr)(j)-qd(j)) + d->qfrc_bias[j];
      d->ctrl[j] = std::clamp(tau, m->actuator_ctrlrange[2 * j], m->actuator_ctrlrange[2 * j + 1]);
    }
    for (int k = 0; k < 6; ++k) d->xfrc_applied[6 * tool_body + k] = 0;
    if (o.push && tm >= o.push->t0 && tm < o.push->t0 + o.push->duration)
      for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * tool_body + k] = o.push->force(k);
    if (mocap >= 0) {
      const Intruder& in = *o.intruder;
      double s = 0;
      if (tm > in.t0) s = std::min(1.0, (tm - in.t0) / in.duration);
      if (tm > in.t0 + in.duration + in.hold) s = std::max(0.0, 1 - (tm - in.t0 - in.duration - in.hold) / in.duration);
      const Vector3d p = frame.to_base(in.from + s * (in.to - in.from));
      for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap + k] = p(k);
    }
    mj_step2(m.get(), d.get());

    // Contacts between the arm (contype 1) and the scene.
    double contact = 0;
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
    }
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
      const double e = (ref - tool).norm() / frame.unit;
      mt.tracking_error_max = std::max(mt.tracking_error_max, e);
      track_sq += e * e;
      ++track_n;
    }
    if (step % std::max(o.record_every, 1) == 0 || status != Status::Running) {
      Eigen::RowVectorXd r(1 + 2 * n + 10);
      r(0) = tm;
      for (int j = 0; j < n; ++j) r(1 + j) = d->qpos[j], r(1 + n + j) = d->qvel[j];
      r.segment(1 + 2 * n, 3) = frame.to_task(step >= settle_steps ? ref : tool).transpose();
      r.segment(4 + 2 * n, 3) = frame.to_task(tool).transpose();
      r.segment(7 + 2 * n, 3) = F.transpose();
      r(10 + 2 * n) = contact;
      rows.push_back(r);
    }
  }
  SimResult res;
  res.log.names = names;
  res.log.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(names.size()));
  for (size_t i = 0; i < rows.size(); ++i) res.log.values.row(static_cast<Eigen::Index>(i)) = rows[i];
  const Vector3d tool(d->site_xpos[3 * tip_site], d->site_xpos[3 * tip_site + 1], d->site_xpos[3 * tip_site + 2]);
  mt.final_error = (frame.to_task(tool) - ro.goal.value_or(model.goal())).norm();
  mt.status = to_string(status);
  mt.reached_goal = status == Status::Converged;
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
  mt.steps = static_cast<int>(step);
  mt.duration = step * dt - o.settle;
  mt.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.metrics = mt;
  return res;
}

}  // namespace lspbd::sim
