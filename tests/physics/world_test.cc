// SPDX-License-Identifier: BSD-3-Clause
// The Bullet world against closed forms and against the model-only code: forward kinematics, the RK4
// reference on the controlled rod, a free pendulum's energy and period, and Bullet's defaults switched off.
#include "physics/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "controllers/impedance.h"
#include "physics/errors.h"
#include "physics/kinematics.h"
#include "physics/single_dof.h"
#include "test_util.h"

namespace phd::physics {
namespace {

using test::source_path;
using test::test_data;

std::shared_ptr<const RobotModel> rod(double tip_kg = 0.66) {
  UrdfLoadOptions opt;
  opt.link_mass_kg["tip"] = tip_kg;
  return std::make_shared<const RobotModel>(load_urdf(source_path("assets/rod/rod.urdf"), opt));
}

void expect_pose_near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tol);
  EXPECT_LT((a.linear() - b.linear()).norm(), tol);
}

TEST(World, BulletLinkPosesMatchForwardKinematics) {
  auto model = std::make_shared<const RobotModel>(load_urdf(test_data("physics/data/chain3.urdf")));
  for (bool fixed : {true, false}) {
    World world({});
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() << 0.3, -0.2, 1.0;
    base.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    BodyOptions bo;
    bo.fixed_base = fixed;
    bo.world_from_root = base;
    const int b = world.add_body(model, bo);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd q(3);
      q << u(rng) * 2.5, u(rng) * 0.4, u(rng) * 3.0;
      world.set_joint_state(b, q, Eigen::VectorXd::Zero(3));
      std::vector<Eigen::Isometry3d> fk, bullet;
      forward_kinematics(*model, world.root_pose(b), q, fk);
      world.link_poses(b, bullet);
      ASSERT_EQ(fk.size(), bullet.size());
      for (size_t l = 0; l < fk.size(); ++l) expect_pose_near(fk[l], bullet[l], 1e-9);
      expect_pose_near(world.root_pose(b), base, 1e-12);
      EXPECT_TRUE(world.joint_positions(b).isApprox(q, 1e-12));
    }
  }
}

// The controlled rod of eq. 11/12 in Bullet and in the RK4 reference: same torques, same motion.
TEST(World, BulletAgreesWithRk4OnTheControlledRod) {
  for (double tip : {0.66, 4.56}) {
    auto model = rod(tip);
    const Eigen::Vector3d g(0, 0, -9.81);
    const SingleDofDynamics dyn = single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), g);
    World world({.dt_s = 1e-3, .gravity_mps2 = g});
    BodyOptions bo;
    bo.collisions = false;
    world.add_body(model, bo);
    Rk4SingleDof ref(dyn);
    const ctrl::PhdParams phd{20.0, 0.3, 0.0, 5e-4};
    Eigen::VectorXd q(1), qd(1), tau(1);
    double max_err = 0.0, max_q = 0.0;
    for (int i = 0; i < 10000; ++i) {
      const double t = i * 1e-3;
      const double chirp = 0.3 * std::sin(2.0 * M_PI * (0.2 * t + 0.05 * t * t));
      world.joint_positions(0, q);
      world.joint_velocities(0, qd);
      const double gcomp = -dyn.gravity_torque_Nm(q[0]);
      tau[0] = ctrl::phd_torque(phd, -q[0], -qd[0]).total_Nm() + gcomp + chirp;
      const double tau_ref = ctrl::phd_torque(phd, -ref.q_rad, -ref.qd_rad_s).total_Nm() -
                             dyn.gravity_torque_Nm(ref.q_rad) + chirp;
      world.set_joint_torques(0, tau);
      world.step();
      ref.step(1e-3, tau_ref);
      world.joint_positions(0, q);
      max_err = std::max(max_err, std::abs(q[0] - ref.q_rad));
      max_q = std::max(max_q, std::abs(ref.q_rad));
    }
    // Bullet integrates semi-implicitly (first order); at 1 kHz on a <= 1.6 Hz system the documented
    // agreement is 1 % of the motion's amplitude.
    std::printf("Bullet vs RK4, tip %.2f kg: max |q_bullet - q_rk4| = %.3g rad (%.3g %% of max |q| = %.3g rad)\n", tip,
                max_err, 100.0 * max_err / max_q, max_q);
    EXPECT_GT(max_q, 0.01);
    EXPECT_LT(max_err, 0.01 * max_q) << "tip " << tip << " kg: max error " << max_err << " rad of " << max_q;
  }
}

// A free undamped pendulum conserves energy, and swings with the small-angle period 2 pi sqrt(J / (m g l)).
TEST(World, FreePendulumConservesEnergyAndMatchesItsPeriod) {
  auto model = rod(0.66);
  const Eigen::Vector3d g(0, 0, -9.81);
  const SingleDofDynamics dyn = single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), g);
  World world({.dt_s = 1e-3, .gravity_mps2 = g});
  BodyOptions bo;
  bo.collisions = false;
  bo.joint_limits = false;
  world.add_body(model, bo);
  const double q_hang = M_PI / 2.0, amp = 0.05;  // q = pi/2: the rod hangs straight down
  Eigen::VectorXd q(1), qd(1);
  q[0] = q_hang + amp;
  qd[0] = 0.0;
  world.set_joint_state(0, q, qd);
  auto energy = [&](double qq, double vv) { return 0.5 * dyn.inertia_kgm2 * vv * vv + dyn.potential_energy_J(qq); };
  const double e0 = energy(q[0], 0.0);
  const double swing_energy = energy(q[0], 0.0) - energy(q_hang, 0.0);
  std::vector<double> crossings;
  double prev = amp, max_drift = 0.0;
  for (int i = 1; i <= 20000; ++i) {
    world.step();
    world.joint_positions(0, q);
    world.joint_velocities(0, qd);
    max_drift = std::max(max_drift, std::abs(energy(q[0], qd[0]) - e0));
    const double x = q[0] - q_hang;
    if (prev < 0.0 && x >= 0.0) crossings.push_back((i - 1 + prev / (prev - x)) * 1e-3);
    prev = x;
  }
  ASSERT_GE(crossings.size(), 10u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double arm = dyn.com_joint_m.norm();
  const double analytic = 2.0 * M_PI * std::sqrt(dyn.inertia_kgm2 / (dyn.mass_kg * 9.81 * arm));
  std::printf("free pendulum: period %.6f s, analytic %.6f s; energy drift %.3g J of %.3g J swing energy\n", period,
              analytic * (1.0 + amp * amp / 16.0), max_drift, swing_energy);
  EXPECT_NEAR(period, analytic * (1.0 + amp * amp / 16.0), 1e-3 * analytic);
  EXPECT_LT(max_drift, 0.01 * swing_energy) << "energy drift " << max_drift << " J of " << swing_energy;
}

// Bullet's defaults (damping 0.04, joint speed clamp at 100 rad/s) are off.
TEST(World, NoDefaultDampingAndNoSpeedClamp) {
  auto model = rod(0.66);
  World world({.dt_s = 1e-3, .gravity_mps2 = Eigen::Vector3d::Zero()});
  BodyOptions bo;
  bo.collisions = false;
  bo.joint_limits = false;
  world.add_body(model, bo);
  Eigen::VectorXd q(1), qd(1);
  q[0] = 0.0;
  qd[0] = 250.0;
  world.set_joint_state(0, q, qd);
  for (int i = 0; i < 1000; ++i) world.step();
  EXPECT_NEAR(world.joint_velocities(0)[0], 250.0, 1e-9);
}

// A floating body under gravity falls on a parabola with its orientation and spin unchanged.
TEST(World, FloatingBaseFallsFreely) {
  auto model = std::make_shared<const RobotModel>(load_urdf(test_data("physics/data/chain3.urdf")));
  World world({.dt_s = 1e-3});
  BodyOptions bo;
  bo.fixed_base = false;
  bo.collisions = false;
  bo.world_from_root.translation() << 0, 0, 10;
  const int b = world.add_body(model, bo);
  const Eigen::Vector3d c0 = world.center_of_mass(b);
  for (int i = 0; i < 1000; ++i) world.step();
  const Eigen::Vector3d c1 = world.center_of_mass(b);
  EXPECT_NEAR(c1.z() - c0.z(), -0.5 * 9.81 * 1.0, 0.01);  // semi-implicit Euler: error ~ g dt t / 2
  EXPECT_NEAR(c1.x(), c0.x(), 1e-9);
  EXPECT_NEAR(world.root_linear_velocity(b).z(), -9.81, 1e-6);
}

TEST(World, SetRootStateRoundTrips) {
  auto model = std::make_shared<const RobotModel>(load_urdf(test_data("physics/data/chain3.urdf")));
  World world({});
  BodyOptions bo;
  bo.fixed_base = false;
  const int b = world.add_body(model, bo);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << 1, 2, 3;
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Eigen::Vector3d v(0.1, -0.2, 0.3), w(0.5, 0.1, -0.4);
  world.set_root_state(b, pose, v, w);
  expect_pose_near(world.root_pose(b), pose, 1e-12);
  EXPECT_TRUE(world.root_linear_velocity(b).isApprox(v, 1e-12));
  EXPECT_TRUE(world.root_angular_velocity(b).isApprox(w, 1e-12));
}

TEST(World, DivergenceIsReportedWithTimeAndJoint) {
  auto model = rod(0.66);
  World world({.dt_s = 1e-3, .gravity_mps2 = Eigen::Vector3d::Zero()});
  BodyOptions bo;
  bo.collisions = false;
  bo.joint_limits = false;
  world.add_body(model, bo);
  Eigen::VectorXd q(1), qd(1), tau(1);
  try {
    for (int i = 0; i < 10000; ++i) {
      world.joint_positions(0, q);
      world.joint_velocities(0, qd);
      tau[0] = -1e7 * q[0] + 1.0;  // omega dt >> 2: the explicit loop is unstable
      world.set_joint_torques(0, tau);
      world.step();
      world.check_state(0);
    }
    FAIL() << "expected divergence";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rod_joint"), std::string::npos) << msg;
    EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace phd::physics

namespace phd::physics {
namespace {

std::shared_ptr<const RobotModel> rod_with_dynamics(double damping, double friction) {
  std::ifstream f(source_path("assets/rod/rod.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string from = "<dynamics damping=\"0\" friction=\"0\"/>";
  urdf.replace(urdf.find(from), from.size(),
               "<dynamics damping=\"" + std::to_string(damping) + "\" friction=\"" + std::to_string(friction) + "\"/>");
  for (size_t at; (at = urdf.find("\"meshes/")) != std::string::npos;) urdf.replace(at + 1, 7, source_path("assets/rod/meshes/"));
  return std::make_shared<const RobotModel>(load_urdf(test::write_temp("rod_dynamics.urdf", urdf)));
}

// URDF <dynamics damping>: a spinning rod without gravity slows as qd0 exp(-c t / J).
TEST(World, UrdfJointDampingDecaysSpeedExponentially) {
  auto model = rod_with_dynamics(0.05, 0.0);
  const double J = single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()).inertia_kgm2;
  World world({.dt_s = 1e-3, .gravity_mps2 = Eigen::Vector3d::Zero()});
  BodyOptions bo;
  bo.collisions = false;
  bo.joint_limits = false;
  world.add_body(model, bo);
  world.set_joint_state(0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 2.0));
  for (int i = 0; i < 2000; ++i) world.step();
  EXPECT_NEAR(world.joint_velocities(0)[0], 2.0 * std::exp(-0.05 * 2.0 / J), 2e-3);
}

// Joint limits hold a joint driven against them (also without colliders).
TEST(World, JointLimitsHold) {
  World world({.dt_s = 1e-3, .gravity_mps2 = Eigen::Vector3d::Zero()});
  BodyOptions bo;
  bo.collisions = false;
  world.add_body(rod_with_dynamics(0.0, 0.0), bo);
  for (int i = 0; i < 3000; ++i) {
    world.set_joint_torques(0, Eigen::VectorXd::Constant(1, 2.0));
    world.step();
  }
  EXPECT_NEAR(world.joint_positions(0)[0], 2.5, 0.02);  // upper limit 2.5 rad
}

// URDF <dynamics friction>: a torque below the friction level does not move the joint; above it, it does.
TEST(World, UrdfJointFrictionHoldsBelowItsLevel) {
  auto model = rod_with_dynamics(0.0, 0.5);
  for (double tau : {0.3, 1.0}) {
    World world({.dt_s = 1e-3, .gravity_mps2 = Eigen::Vector3d::Zero()});
    BodyOptions bo;
    bo.collisions = false;  // constraints must work without colliders too
    bo.joint_limits = false;
    world.add_body(model, bo);
    for (int i = 0; i < 1000; ++i) {
      world.set_joint_torques(0, Eigen::VectorXd::Constant(1, tau));
      world.step();
    }
    if (tau < 0.5) {
      EXPECT_NEAR(world.joint_positions(0)[0], 0.0, 1e-6);
    } else {
      EXPECT_GT(world.joint_positions(0)[0], 0.1);
    }
  }
}

}  // namespace
}  // namespace phd::physics
