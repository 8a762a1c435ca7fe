// The arm's dynamics (KDL, from the URDF) against MuJoCo's of the MJCF, and the momentum observer against
// closed forms: with a known force on a link (MuJoCo xfrc_applied, at the link's centre of mass) the residual
// r follows r_dot = K_O (J^T F - r), J the Jacobian of that point computed by MuJoCo (independent of KDL);
// without contact r stays below the release thresholds, with sensor noise too. Isolation names the link.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/robot/observer.hpp"
#include "lspbd/sim/simulation.hpp"
#include "support/alloc_counter.hpp"

using namespace lspbd;
using namespace lspbd::robot;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
const std::filesystem::path kModels = LSPBD_MODELS_DIR;

struct Mj {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Mj() {
    char err[1000] = "";
    m = mj_loadXML((kModels / "iiwa14.xml").c_str(), nullptr, err, sizeof err);
    if (!m) throw std::runtime_error(err);
    d = mj_makeData(m);
  }
  ~Mj() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Mj(const Mj&) = delete;
  Mj& operator=(const Mj&) = delete;
};

// J^T F for a force F at the centre of mass of `body` (what xfrc_applied does), from MuJoCo's Jacobian.
VectorXd jt_f(const Mj& s, int body, const Vector3d& F) {
  std::vector<mjtNum> jacp(3 * s.m->nv), jacr(3 * s.m->nv);
  mj_jac(s.m, s.d, jacp.data(), jacr.data(), s.d->xipos + 3 * body, body);
  VectorXd t(s.m->nv);
  for (int j = 0; j < s.m->nv; ++j) t(j) = jacp[j] * F(0) + jacp[s.m->nv + j] * F(1) + jacp[2 * s.m->nv + j] * F(2);
  return t;
}

struct ObsRun {
  double worst_free = 0;      // N m: largest |r_j| before the force
  double worst_tracking = 0;  // N m: largest |r - filtered J^T F| while the force acts
  double worst_steady = 0;    // N m: largest |r - J^T F| from 10 time constants after the force starts
  double jtf_norm = 0;        // N m: |J^T F| at the end of the force
  int contact_joint = -2;     // at the end of the force
  int expected_joint = -1;    // the last joint whose closed-form torque exceeds its release threshold
  VectorXd worst_free_joint = VectorXd::Zero(7);
  bool detected_before = false, detected_during = false;
  Vector3d force_estimate = Vector3d::Zero();
};

// The arm tracks a joint-space sine (Coriolis at work) under PD + MuJoCo's gravity and bias compensation;
// from t1 to t2 the force F acts on `body`. The observer reads qpos, qvel and the applied motor torques.
ObsRun run(const char* body_name, const Vector3d& F, bool noise, double t1 = 1.0, double t2 = 2.5, double t_end = 2.5) {
  Mj s;
  const Arm arm = Arm::from_urdf(kModels / "iiwa14.urdf", "tool_tip");
  const int n = 7, body = mj_name2id(s.m, mjOBJ_BODY, body_name);
  ObserverParams p;
  p.armature = Eigen::Map<const VectorXd>(s.m->dof_armature, n);
  p.viscous = Eigen::Map<const VectorXd>(s.m->dof_damping, n);
  const double dt = s.m->opt.timestep;
  MomentumObserver obs(arm, p, dt);
  const VectorXd q0 = sim::preferred_posture(arm);
  for (int j = 0; j < n; ++j) s.d->qpos[j] = q0(j);
  mj_forward(s.m, s.d);
  const double kp[] = {2000, 2000, 1200, 1200, 400, 150, 60}, kd[] = {120, 120, 60, 60, 12, 4, 1.5};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const sim::SensorNoise sn;
  auto nz = [&](double sigma) { return noise ? sigma * g(rng) : 0.0; };
  VectorXd q(n), qd(n), tau = VectorXd::Zero(n), expected = VectorXd::Zero(n);
  ObsRun out;
  const double K = p.gain;
  for (int k = 0; k * dt < t_end; ++k) {
    const double t = k * dt;
    mj_step1(s.m, s.d);
    for (int j = 0; j < n; ++j) q(j) = s.d->qpos[j] + nz(sn.q), qd(j) = s.d->qvel[j] + nz(sn.qd);
    VectorXd tau_meas = tau;
    for (int j = 0; j < n; ++j) tau_meas(j) += nz(sn.tau);
    if (k == 0)
      obs.reset(q, qd);
    else
      obs.update(q, qd, tau_meas);
    const bool on = t >= t1 && t < t2;
    // The closed form, stepped as the observer is: r_k+1 = r_k + K dt (tau_ext,k - r_k).
    const VectorXd ext = on ? jt_f(s, body, F) : VectorXd::Zero(n);
    if (t < t1) out.worst_free = std::max(out.worst_free, obs.residual().cwiseAbs().maxCoeff());
    if (t < t1) out.worst_free_joint = out.worst_free_joint.cwiseMax(VectorXd(obs.residual().cwiseAbs()));
    if (t < t1) out.detected_before = out.detected_before || obs.in_contact();
    if (t > t1 && t < t2) {
      // Isolation as the closed form gives it: the last joint whose filtered torque is significant, the
      // largest over the contact (the observer keeps the most distal link it has seen).
      if (obs.in_contact())
        for (int j = 0; j < n; ++j)
          if (std::abs(expected(j)) > obs.threshold_off()(j)) out.expected_joint = std::max(out.expected_joint, j);
      out.worst_tracking = std::max(out.worst_tracking, (obs.residual() - expected).cwiseAbs().maxCoeff());
      out.detected_during = out.detected_during || obs.in_contact();
    }
    if (t > t1 + 10 / K && t < t2)
      out.worst_steady = std::max(out.worst_steady, (obs.residual() - ext).cwiseAbs().maxCoeff());
    if (t + dt >= t2 && t < t2) {
      out.jtf_norm = ext.norm();
      out.contact_joint = obs.contact_joint();

      out.force_estimate = obs.contact_force(q);
    }
    expected += K * dt * (ext - expected);
    for (int j = 0; j < n; ++j) {
      const double a = 0.3, w = 2 * M_PI * 0.5;  // 0.3 rad at 0.5 Hz on every joint
      const double qr = q0(j) + a * std::sin(w * t), qdr = a * w * std::cos(w * t);
      const double u = kp[j] * (qr - q(j)) + kd[j] * (qdr - qd(j)) + s.d->qfrc_bias[j];
      s.d->ctrl[j] = std::clamp(u, s.m->actuator_ctrlrange[2 * j], s.m->actuator_ctrlrange[2 * j + 1]);
    }
    for (int k6 = 0; k6 < 6; ++k6) s.d->xfrc_applied[6 * body + k6] = on && k6 < 3 ? F(k6) : 0.0;
    mj_step2(s.m, s.d);
    for (int j = 0; j < n; ++j) tau(j) = s.d->qfrc_actuator[j];
  }
  return out;
}
}  // namespace

TEST(Dynamics, KdlFromTheUrdfAgreesWithMujocoFromTheMjcf) {
  Mj s;
  const Arm arm = Arm::from_urdf(kModels / "iiwa14.urdf", "tool_tip");
  std::mt19937_64 rng(3);
  JointMatrix M;
  JointVector c, g, c0;
  double worst_m = 0, worst_bias = 0;
  for (int t = 0; t < 50; ++t) {
    VectorXd q(7), qd(7);
    for (int j = 0; j < 7; ++j) {
      q(j) = std::uniform_real_distribution<double>(arm.limits().lower(j), arm.limits().upper(j))(rng);
      qd(j) = std::uniform_real_distribution<double>(-1, 1)(rng);
      s.d->qpos[j] = q(j), s.d->qvel[j] = qd(j);
    }
    mj_forward(s.m, s.d);
    std::vector<mjtNum> full(49);
    mj_fullM(s.m, full.data(), s.d->qM);
    arm.dynamics(q, qd, M, c, g);
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j)
        worst_m = std::max(worst_m, std::abs(M(i, j) + (i == j ? s.m->dof_armature[i] : 0.0) - full[7 * i + j]));
      // MuJoCo's qfrc_bias is C qd + g; damping is passive (qfrc_passive), not in it.
      worst_bias = std::max(worst_bias, std::abs(c(i) + g(i) - s.d->qfrc_bias[i]));
    }
    JointMatrix M2;
    JointVector h;
    arm.dynamics(q, qd, M2, h);  // the one-pass form the observer uses
    for (int i = 0; i < 7; ++i) worst_bias = std::max(worst_bias, std::abs(h(i) - s.d->qfrc_bias[i]));
  }
  std::cout << "URDF (KDL) vs MJCF (MuJoCo): M within " << worst_m << " kg m^2, C qd + g within " << worst_bias
            << " N m\n";
  EXPECT_LT(worst_m, 1e-6);
  EXPECT_LT(worst_bias, 1e-6);
}

TEST(MomentumObserver, ConvergesToTheExternalTorqueOfAKnownForce) {
  const Vector3d F(0, 30, -20);  // N, base frame, 36 N
  const ObsRun r = run("link_4", F, false);
  std::cout << "force on link_4: |J^T F| " << r.jtf_norm << " N m; r vs the first-order closed form within "
            << r.worst_tracking << " N m; after 10/K_O vs J^T F within " << r.worst_steady
            << " N m; free motion |r| <= " << r.worst_free << " N m; isolated joint " << r.contact_joint
            << "; estimate " << r.force_estimate.transpose() << " N\n";
  EXPECT_LT(r.worst_tracking, 0.05);  // N m: the discrete observer is exact for MuJoCo's integrator up to round-off
  EXPECT_LT(r.worst_steady, 0.05 * r.jtf_norm);
  EXPECT_LT(r.worst_free, 0.05);
  EXPECT_FALSE(r.detected_before);
  EXPECT_TRUE(r.detected_during);
  // Isolation by the last significant joint: link_4's centre of mass lies 6 cm from joint 4's axis, so joint 4
  // feels little of the force and the isolation names the link before it, as the closed form says it must.
  EXPECT_EQ(r.contact_joint, r.expected_joint);
}

TEST(MomentumObserver, IsolatesTheLinkAndEstimatesTheForce) {
  // A force at the tool's centre of mass passes through joint 7's axis: joints 1-6 see it, joint 7 does not,
  // so the isolation names link_6 (the last joint that feels it); on link_2 it names link_2.
  const ObsRun tool = run("tool", Vector3d(25, 0, 0), false);
  std::cout << "tool: joint " << tool.contact_joint << ", estimate " << tool.force_estimate.transpose() << " N\n";
  EXPECT_EQ(tool.contact_joint, 5);
  EXPECT_EQ(tool.contact_joint, tool.expected_joint);
  const ObsRun l2 = run("link_2", Vector3d(150, 0, 0), false);
  std::cout << "link_2: joint " << l2.contact_joint << ", estimate " << l2.force_estimate.transpose() << " N\n";
  EXPECT_EQ(l2.contact_joint, 1);
  EXPECT_EQ(l2.contact_joint, l2.expected_joint);
}

TEST(MomentumObserver, NoDetectionWithoutContactWithSensorNoise) {
  const ObsRun r = run("link_4", Vector3d::Zero(), true, 1.0, 5.0, 5.0);
  std::cout << "free motion with sensor noise: |r_j| <= " << r.worst_free_joint.transpose() << " N m\n";
  EXPECT_FALSE(r.detected_before);
  EXPECT_FALSE(r.detected_during);
}

TEST(MomentumObserver, StepAllocatesNothingAndBadParametersAreRefused) {
  const Arm arm = Arm::from_urdf(kModels / "iiwa14.urdf", "tool_tip");
  MomentumObserver obs(arm, {}, 0.001);
  VectorXd q = sim::preferred_posture(arm), qd = VectorXd::Constant(7, 0.1), tau = VectorXd::Zero(7);
  obs.reset(q, qd);
  if (test::alloc_counting_available()) {
    test::AllocCounter count;
    for (int k = 0; k < 100; ++k) obs.update(q, qd, tau);
    (void)obs.contact_force(q);
    // Without motor torques gravity is an external torque to the observer: a contact, isolated.
    EXPECT_TRUE(obs.in_contact());
    (void)obs.touched(q);
    EXPECT_EQ(count.count(), 0u);
  }
  ObserverParams bad;
  bad.gain = 2000;  // K dt >= 1: the discrete observer would be unstable
  try {
    MomentumObserver o(arm, bad, 0.001);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("gain must be in (0, 1/dt)"), std::string::npos) << e.what();
  }
  bad = {};
  bad.armature = VectorXd::Zero(3);
  EXPECT_THROW(MomentumObserver(arm, bad, 0.001), InvalidArgument);
}

// Isolation of a touch on the side of each link: a force normal to the link's capsule (toward its axis, as a
// frictionless contact pushes), at the middle of its segment, from four directions around it. The link that
// was touched is the expectation; the torques alone name the link before a roll link (links 3, 5, 7, whose
// capsule lies along their own joint's axis, so that the force gives that joint no torque), and touched()
// must still name the touched one, or both links where the torques cannot tell (links 2 and 3).
TEST(MomentumObserver, NamesTheTouchedLinkForANormalForceOnItsSide) {
  const Arm arm = Arm::from_urdf(kModels / "iiwa14.urdf", "tool_tip");
  const int n = 7;
  int right = 0, total = 0;
  for (int link = 2; link <= 7; ++link)
    for (int dir = 0; dir < 4; ++dir) {
      Mj s;
      const int body = mj_name2id(s.m, mjOBJ_BODY, ("link_" + std::to_string(link)).c_str());
      ObserverParams p;
      p.armature = Eigen::Map<const VectorXd>(s.m->dof_armature, n);
      p.viscous = Eigen::Map<const VectorXd>(s.m->dof_damping, n);
      MomentumObserver obs(arm, p, s.m->opt.timestep);
      const VectorXd q0 = sim::preferred_posture(arm);
      for (int j = 0; j < n; ++j) s.d->qpos[j] = q0(j);
      mj_forward(s.m, s.d);
      const double kp[] = {2000, 2000, 1200, 1200, 400, 150, 60}, kd[] = {120, 120, 60, 60, 12, 4, 1.5};
      VectorXd q(n), qd(n), tau = VectorXd::Zero(n);
      TouchedLink touched{-2, -2};
      const double dt = s.m->opt.timestep;
      for (int k = 0; k * dt < 1.5; ++k) {
        mj_step1(s.m, s.d);
        for (int j = 0; j < n; ++j) q(j) = s.d->qpos[j], qd(j) = s.d->qvel[j];
        if (k == 0)
          obs.reset(q, qd);
        else
          obs.update(q, qd, tau);
        // The segment of the link in the base frame: from its joint's origin to the next (the tip for link 7).
        Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1> o;
        arm.joint_origins(q, o);
        const Vector3d a = o.col(link - 1), b = o.col(link), mid = 0.5 * (a + b), d = (b - a).normalized();
        const Vector3d u = d.unitOrthogonal(), w = d.cross(u);
        const double ang = M_PI / 2 * dir + 0.3;
        const Vector3d normal = std::cos(ang) * u + std::sin(ang) * w;  // outward
        const bool on = k * dt >= 0.5;
        mju_zero(s.d->qfrc_applied, s.m->nv);
        if (on) {
          const Vector3d F = -120.0 * normal, at = mid + 0.06 * normal, torque = Vector3d::Zero();
          mj_applyFT(s.m, s.d, F.data(), torque.data(), at.data(), body, s.d->qfrc_applied);
        }
        if (k * dt > 1.2 && obs.in_contact()) touched = obs.touched(q);
        for (int j = 0; j < n; ++j) {
          const double u_ = kp[j] * (q0(j) - q(j)) - kd[j] * qd(j) + s.d->qfrc_bias[j];
          s.d->ctrl[j] = std::clamp(u_, s.m->actuator_ctrlrange[2 * j], s.m->actuator_ctrlrange[2 * j + 1]);
        }
        mj_step2(s.m, s.d);
        for (int j = 0; j < n; ++j) tau(j) = s.d->qfrc_actuator[j];
      }
      std::cout << "link_" << link << " dir " << dir << ": last significant joint " << obs.contact_joint() + 1
                << ", touched " << (touched.joint >= 0 ? arm.joint_link(touched.joint) : std::string("none"))
                << (touched.alternative >= 0 ? " or " + arm.joint_link(touched.alternative) : std::string()) << "\n";
      ++total;
      if (link <= 3) {
        // Two torques (joints 1, 2) for a normal force and its place: link_2 and link_3 both fit exactly.
        EXPECT_EQ(touched.joint, 1) << "link_" << link << " from direction " << dir;
        EXPECT_EQ(touched.alternative, 2) << "link_" << link << " from direction " << dir;
        right += touched.joint == link - 1 || touched.alternative == link - 1;
      } else {
        EXPECT_EQ(touched.joint, link - 1) << "link_" << link << " from direction " << dir;
        EXPECT_EQ(touched.alternative, -1) << "link_" << link << " from direction " << dir;
        right += touched.joint == link - 1;
      }
    }
  std::cout << right << " of " << total << " touches named right\n";
}
