// Arm kinematics from the URDF against independent expectations: the straight-up pose (1.306 m to the
// flange), the Jacobian against finite differences, IK round trips on seeded random poses, the MJCF model
// against the URDF; the differential IK's limits and the admittance's closed forms.
#include <gtest/gtest.h>

#include <random>

#include "lspbd/core/error.hpp"
#include "lspbd/robot/admittance.hpp"
#include "lspbd/robot/arm.hpp"
#include "lspbd/robot/diff_ik.hpp"
#include "lspbd/sim/simulation.hpp"
#include "support/alloc_counter.hpp"
#include "support/temp_dir.hpp"

using namespace lspbd;
using namespace lspbd::robot;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
const std::filesystem::path kModels = LSPBD_MODELS_DIR;
Arm iiwa(const char* tip = "tool_tip") { return Arm::from_urdf(kModels / "iiwa14.urdf", tip); }
VectorXd random_q(const Arm& a, std::mt19937_64& rng, double shrink = 1.0) {
  VectorXd q(a.dof());
  for (int j = 0; j < a.dof(); ++j)
    q(j) = std::uniform_real_distribution<double>(shrink * a.limits().lower(j), shrink * a.limits().upper(j))(rng);
  return q;
}
}  // namespace

TEST(Arm, StraightUpAtZeroWithTheDataSheetLengths) {
  const Arm flange = iiwa("flange");
  ASSERT_EQ(flange.dof(), 7);
  const Eigen::Isometry3d T = flange.forward(VectorXd::Zero(7));
  EXPECT_NEAR((T.translation() - Vector3d(0, 0, 0.36 + 0.42 + 0.40 + 0.126)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(T.linear().isIdentity(1e-12));
  EXPECT_NEAR(iiwa().forward(VectorXd::Zero(7)).translation().z(), 1.406, 1e-12);  // + the 100 mm tool
  // Limits as the issue gives them (deg, deg/s).
  const double lim[] = {170, 120, 170, 120, 170, 120, 175}, vel[] = {85, 85, 100, 75, 130, 135, 135};
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(flange.limits().upper(j), lim[j] * M_PI / 180, 1e-9);
    EXPECT_NEAR(flange.limits().lower(j), -lim[j] * M_PI / 180, 1e-9);
    EXPECT_NEAR(flange.limits().velocity(j), vel[j] * M_PI / 180, 1e-9);
  }
  // Elbow at 90 degrees (joint 4 about -y): the forearm and wrist point along +x.
  VectorXd q = VectorXd::Zero(7);
  q(3) = -M_PI / 2;
  EXPECT_NEAR((flange.forward(q).translation() - Vector3d(0.40 + 0.126, 0, 0.78)).norm(), 0.0, 1e-12);
}

TEST(Arm, JacobianMatchesFiniteDifferences) {
  const Arm a = iiwa();
  std::mt19937_64 rng(3);
  Jacobian J(6, 7);
  for (int t = 0; t < 200; ++t) {
    const VectorXd q = random_q(a, rng);
    a.jacobian(q, J);
    const Eigen::Isometry3d T = a.forward(q);
    for (int j = 0; j < 7; ++j) {
      const double h = 1e-6;
      VectorXd qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const Eigen::Isometry3d Tp = a.forward(qp), Tm = a.forward(qm);
      const Vector3d dv = (Tp.translation() - Tm.translation()) / (2 * h);
      const Vector3d dw = orientation_error(Tp.linear(), Tm.linear()) / (2 * h);
      EXPECT_LT((J.col(j).head<3>() - dv).norm(), 1e-7) << "joint " << j;
      EXPECT_LT((J.col(j).tail<3>() - dw).norm(), 1e-7) << "joint " << j;
    }
    (void)T;
  }
}

// The observer's contact point geometry: the joint origins' tip is the forward kinematics' tip; the point
// Jacobian of joint j's link at joint j+1's origin (a point fixed to that link) is the finite difference of
// that origin, and at the tip on the last link it is the full Jacobian's linear part. Allocation-free.
TEST(Arm, PointJacobianMatchesFiniteDifferencesOfTheJointOrigins) {
  const Arm a = iiwa();
  std::mt19937_64 rng(11);
  using Origins = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints + 1>;
  Origins o, op, om;
  PointJacobian Jp;
  Jacobian J(6, 7);
  for (int t = 0; t < 100; ++t) {
    const VectorXd q = random_q(a, rng);
    {
      const test::AllocCounter count;
      a.joint_origins(q, o);
      a.point_jacobian(q, 6, o.col(7), Jp);
      if (test::alloc_counting_available()) EXPECT_EQ(count.count(), 0u);
    }
    EXPECT_LT((o.col(7) - a.forward(q).translation()).norm(), 1e-12);
    a.jacobian(q, J);
    EXPECT_LT((Jp - J.topRows<3>()).norm(), 1e-12);
    for (int j = 0; j < 7; ++j) {
      a.point_jacobian(q, j, o.col(j + 1), Jp);
      for (int k = 0; k < 7; ++k) {
        const double h = 1e-6;
        VectorXd qp = q, qm = q;
        qp(k) += h;
        qm(k) -= h;
        a.joint_origins(qp, op);
        a.joint_origins(qm, om);
        const Vector3d d = (op.col(j + 1) - om.col(j + 1)) / (2 * h);
        EXPECT_LT((Jp.col(k) - d).norm(), 1e-7) << "link " << j << ", joint " << k;
      }
    }
  }
}

TEST(Arm, InverseKinematicsRoundTripsOnSeededRandomPoses) {
  const Arm a = iiwa();
  std::mt19937_64 rng(11);
  const int trials = 5000;
  int ok = 0;
  double worst = 0;
  for (int t = 0; t < trials; ++t) {
    const VectorXd q = random_q(a, rng);
    const Eigen::Isometry3d target = a.forward(q);
    const VectorXd seed = random_q(a, rng);  // from an unrelated configuration
    IkOptions o;
    o.seed = static_cast<unsigned>(t);
    const IkResult r = a.inverse(target, seed, o);
    const Eigen::Isometry3d got = a.forward(r.q);
    const double pe = (got.translation() - target.translation()).norm();
    if (r.ok && pe <= 1e-6 && a.within_limits(r.q))
      ++ok;
    else
      std::cout << "fail: pe " << pe << " oe " << r.orientation_error << " inside " << a.within_limits(r.q)
                << " starts " << r.starts << " q " << q.transpose() << "\n";
    worst = std::max(worst, pe);
  }
  const double share = static_cast<double>(ok) / trials;
  RecordProperty("ik_success_share", std::to_string(share));
  std::cout << "IK: " << ok << "/" << trials << " within 1e-6 m and the limits (worst " << worst << " m)\n";
  EXPECT_GE(share, 0.999);
}

TEST(Arm, MjcfModelAgreesWithTheUrdf) {
  const Arm tip = iiwa(), flange = iiwa("flange");
  std::mt19937_64 rng(5);
  for (int t = 0; t < 50; ++t) {
    const VectorXd q = random_q(tip, rng);
    EXPECT_LT((sim::mjcf_site_position(kModels / "iiwa14.xml", q, "tool_tip") - tip.forward(q).translation()).norm(),
              1e-9);
    EXPECT_LT((sim::mjcf_site_position(kModels / "iiwa14.xml", q, "flange") - flange.forward(q).translation()).norm(),
              1e-9);
  }
}

TEST(Arm, BadUrdfsAreClearErrors) {
  test::TempDir dir;
  EXPECT_THROW((void)Arm::from_urdf(dir.path() / "missing.urdf", "tool_tip"), InputError);
  try {
    (void)Arm::from_urdf_string("<robot name='x'><link name='a'/><joint name='j' type='revolute'>", "a", "",
                                "bad.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf: not a valid URDF"), std::string::npos) << e.what();
  }
  try {
    (void)Arm::from_urdf(kModels / "iiwa14.urdf", "gripper");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no link 'gripper'"), std::string::npos) << e.what();
  }
  const std::string no_limit =
      "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
      "<child link='b'/><axis xyz='0 0 1'/></joint></robot>";
  EXPECT_THROW((void)Arm::from_urdf_string(no_limit, "b", "", "x.urdf"), InputError);
}

TEST(DiffIk, NeverLeavesTheJointOrSpeedLimitsAndAllocatesNothing) {
  const Arm a = iiwa();
  DiffIk ik(a, {}, sim::preferred_posture(a));
  std::mt19937_64 rng(7);
  const double dt = 0.001;
  for (int run = 0; run < 20; ++run) {
    VectorXd q = random_q(a, rng, 0.9), qd(7), before(7);
    // Targets far out of reach, fast: the IK must clamp.
    const Vector3d target = Vector3d::Random() * 3;
    const Vector3d v = Vector3d::Random() * 5;
    test::AllocCounter c;
    for (int k = 0; k < 2000; ++k) {
      before = q;
      (void)ik.step(target, v, sim::tool_down(), dt, q, q, qd);
      ASSERT_TRUE(a.within_limits(q)) << "run " << run << " step " << k;
      for (int j = 0; j < 7; ++j) ASSERT_LE(std::abs(q(j) - before(j)) / dt, a.limits().velocity(j) * (1 + 1e-9));
    }
    if (test::alloc_counting_available()) EXPECT_EQ(c.count(), 0u);
  }
}

TEST(DiffIk, FollowsAReachableLineWithTheOrientationLocked) {
  const Arm a = iiwa();
  DiffIk ik(a, {}, sim::preferred_posture(a));
  VectorXd q = sim::preferred_posture(a), qd(7);
  const Eigen::Isometry3d T0 = a.forward(q);
  const double dt = 0.001;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {  // 3 s along y at 0.1 m/s
    const Vector3d x = T0.translation() + Vector3d(0, 0.1 * k * dt, 0);
    (void)ik.step(x, Vector3d(0, 0.1, 0), sim::tool_down(), dt, q, q, qd);
    const Eigen::Isometry3d T = a.forward(q);
    worst = std::max(worst, (T.translation() - (x + Vector3d(0, 0.1 * dt, 0))).norm());
    EXPECT_LT(orientation_error(sim::tool_down(), T.linear()).norm(), 1e-3);
  }
  EXPECT_LT(worst, 1e-3);  // within a millimetre of the line
}

TEST(Admittance, SettlesAtTheDeadbandedForceOverTheStiffnessAndDecays) {
  AdmittanceParams p;
  Admittance adm(p);
  const Vector3d F(30, 0, -40);  // 50 N
  for (int k = 0; k < 20000; ++k) adm.step(F, 0.001);
  const Vector3d expected = F * ((50 - p.threshold) / 50) / p.stiffness;  // K x = F - deadband
  EXPECT_LT((adm.offset() - expected).norm(), 1e-9);
  adm.reset();
  for (int k = 0; k < 1000; ++k) adm.step(Vector3d(p.threshold * 0.99, 0, 0), 0.001);
  EXPECT_EQ(adm.offset().norm(), 0.0);  // below the threshold nothing moves
  for (int k = 0; k < 500; ++k) adm.step(F, 0.001);
  const double pushed = adm.offset().norm();
  for (int k = 0; k < 5000; ++k) adm.step(Vector3d::Zero(), 0.001);
  EXPECT_LT(adm.offset().norm(), 1e-3 * pushed);  // the correction decays once the force is gone
  EXPECT_THROW(Admittance(AdmittanceParams{0, 1, 1, 1, 1}), InvalidArgument);
}
