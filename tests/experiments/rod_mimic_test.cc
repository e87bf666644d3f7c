// SPDX-License-Identifier: BSD-3-Clause
// The rod experiment on a joint that <mimic> joints follow (issue 15 §1): a generated 6-joint arm whose
// hand has a two-jaw gripper; the rod's joint is the first jaw's, its distal tip follows it (multiplier -1,
// a chain: the coupling term of M enters) and the second jaw follows it as a sibling (multiplier -0.8,
// offset 0.1 rad). Bullet's gears keep each follower at multiplier q + offset, and the motion is that of
// the one-coordinate model with J_eff = s' M s and tau_g = s' G.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "experiments/config.h"
#include "experiments/rod_session.h"
#include "experiments/rod_spec.h"
#include "physics/errors.h"
#include "physics/world.h"
#include "tests/physics/byo_models.h"
#include "tests/physics/gripper_model.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

std::string gripper_arm_file() {
  static const std::string path = [] {
    const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_rod_mimic-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "arm.urdf") << test::byo::arm6_urdf("", test::byo::gripper());
    return (d / "arm.urdf").string();
  }();
  return path;
}

constexpr double kQDes = 0.3, kStep = 0.02, kK = 0.15;  // rad, rad, N m/rad

RodSpec spec_of(const std::vector<std::string>& overrides = {}) {
  Config c = Config::load_string("kind = \"rod\"\n[sim]\nduration_s = 1.1\n[robot]\nurdf = \"" + gripper_arm_file() +
                                     "\"\njoint = \"jaw_joint\"\ntip_link = \"jaw1\"\ntip_masses_kg = [0.05]\n"
                                     "[reference]\ntype = \"step\"\nq_des_rad = " + std::to_string(kQDes) +
                                     "\nstep_rad = " + std::to_string(kStep) + "\nstep_time_s = 0.1\n"
                                     "[excitation]\ntype = \"none\"\n[controller.pd]\nk = " + std::to_string(kK) +
                                     "\nb = 0.0\n",
                                 "/tmp/gripper_rod.toml", overrides);
  return read_rod_spec(c);
}

int dof_of(const physics::RobotModel& m, const std::string& joint) { return m.joints[m.joint_index(joint)].dof_index; }

TEST(RodMimic, FollowersStayMovingJointsOfTheRodModel) {
  const RodSpec s = spec_of();
  EXPECT_FALSE(s.locked_positions_rad.count("jaw_tip_joint"));  // followers are not locked
  EXPECT_FALSE(s.locked_positions_rad.count("jaw2_joint"));
  EXPECT_EQ(s.locked_positions_rad.at("finger_joint2"), 0.0);   // the prismatic pair stays locked together
  const auto model = load_rod_model(s, 0.05);
  ASSERT_EQ(model->num_dofs, 3);
  EXPECT_EQ(model->joints[model->dof_joints[physics::rod_dof(*model)]].name, "jaw_joint");
  Eigen::VectorXd q;
  physics::rod_dof_positions(*model, 0.5, q);
  EXPECT_DOUBLE_EQ(q[dof_of(*model, "jaw_tip_joint")], -0.5);
  EXPECT_DOUBLE_EQ(q[dof_of(*model, "jaw2_joint")], -0.8 * 0.5 + 0.1);
  // The gears make a constraint row every step: never the direct (constraint-free) step.
  physics::World world({.dt_s = 1e-3});
  physics::BodyOptions bo;
  bo.collisions = false;
  world.add_body(model, bo);
  world.set_joint_state(0, q, Eigen::VectorXd::Zero(3));
  for (int i = 0; i < 5; ++i) world.step();
  EXPECT_EQ(world.direct_steps(), 0);
}

// A chain (jaw2 follows the tip, which follows the jaw) is composed to its first master, as MoveIt does:
// 0.8 (-1 q) + 0.1 is the sibling relation -0.8 q + 0.1.
TEST(RodMimic, ChainsOfMimicsAreComposed) {
  std::string g = test::byo::gripper();
  const std::string find = R"(<mimic joint="jaw_joint" multiplier="-0.8" offset="0.1"/>)";
  g.replace(g.find(find), find.size(), R"(<mimic joint="jaw_tip_joint" multiplier="0.8" offset="0.1"/>)");
  const fs::path f = fs::path(gripper_arm_file()).parent_path() / "chain.urdf";
  std::ofstream(f) << test::byo::arm6_urdf("", g);
  physics::UrdfLoadOptions opt;
  opt.fixed_base = true;
  const physics::RobotModel m = physics::load_urdf(f.string(), opt);
  const physics::Joint& jaw2 = m.joints[m.joint_index("jaw2_joint")];
  EXPECT_EQ(jaw2.mimic_joint, "jaw_joint");
  EXPECT_DOUBLE_EQ(jaw2.mimic_multiplier, -0.8);
  EXPECT_DOUBLE_EQ(jaw2.mimic_offset, 0.1);
}

// tau_g = s' G is -dV/dq of the same kinematics (V from the COM heights), J_eff differs from the jaw's own J.
TEST(RodMimic, GravityTorqueIsMinusTheSlopeOfThePotential) {
  const RodSpec s = spec_of();
  const auto model = load_rod_model(s, 0.05);
  const physics::SingleDofDynamics d =
      physics::single_dof_dynamics(*model, Eigen::Isometry3d::Identity(), {0.0, 0.0, -9.81}, {}, kQDes);
  ASSERT_TRUE(d.followers);
  for (double q : {-0.4, 0.1, 0.7}) {
    const double h = 1e-6;
    const double slope = (d.potential_energy_J(q + h) - d.potential_energy_J(q - h)) / (2 * h);
    EXPECT_NEAR(d.gravity_torque_Nm(q), -slope, 1e-8) << q;
  }
  EXPECT_GT(std::abs(d.gravity_torque_Nm(kQDes)), 1e-3);
}

// A small PD oscillation (b = 0, gravity compensated) after a 0.02 rad step: its angular frequency is
// sqrt(k / J_eff) within 1 %, and every tick each follower is at multiplier q + offset.
TEST(RodMimic, OscillatesAtTheFrequencyOfJeffAndTheFollowersTrack) {
  const RodSpec s = spec_of();
  const auto model = load_rod_model(s, 0.05);
  RodCaseSim sim(s, s.cases[0], model, 1);
  const double J_eff = sim.inertia_kgm2();
  const int tip = dof_of(*model, "jaw_tip_joint"), jaw2 = dof_of(*model, "jaw2_joint");
  double worst_tracking_rad = 0.0, prev = 0.0, first = -1.0, last = -1.0;
  int crossings = 0;
  while (!sim.done()) {
    const RodSample& x = sim.step();
    const Eigen::VectorXd q = sim.dof_positions_rad();  // after the step
    const double qj = sim.q_rad();
    worst_tracking_rad = std::max({worst_tracking_rad, std::abs(q[tip] + qj), std::abs(q[jaw2] - (-0.8 * qj + 0.1))});
    const double e = x.q_rad - (kQDes + kStep);
    if (x.t_s > 0.1 && prev * e < 0.0) {  // a crossing of the new set point, interpolated
      const double t = x.t_s - 1e-3 * e / (e - prev);
      if (first < 0.0) first = t;
      last = t;
      ++crossings;
    }
    prev = e;
  }
  ASSERT_GE(crossings, 6);
  const double omega_sim = M_PI * (crossings - 1) / (last - first);
  EXPECT_NEAR(omega_sim / std::sqrt(kK / J_eff), 1.0, 0.01) << "J_eff " << J_eff;
  EXPECT_LT(worst_tracking_rad, 1e-12);
  // The followers count: with them locked to the jaw (one rigid body) J is 8 % larger (the parallel tip
  // then turns with the jaw; following, it only translates, and the second jaw adds 0.64 of its own J),
  // and sqrt(k / J) misses the simulated frequency by 4 %.
  physics::RobotModel alone = *model;
  for (physics::Joint& j : alone.joints) j.mimic_joint.clear();
  std::vector<double> locked(alone.joints.size(), 0.0);
  locked[alone.joint_index("jaw_tip_joint")] = -kQDes;
  locked[alone.joint_index("jaw2_joint")] = -0.8 * kQDes + 0.1;
  const double J_jaw = physics::single_dof_dynamics(physics::lock_all_joints_but(alone, alone.joint_index("jaw_joint"), locked),
                                                    Eigen::Isometry3d::Identity(), {0, 0, -9.81}).inertia_kgm2;
  EXPECT_GT(std::abs(omega_sim / std::sqrt(kK / J_jaw) - 1.0), 0.03) << "J_jaw " << J_jaw;
}

// Gravity not compensated: the jaw settles where k (q_des - q) + tau_g(q) = 0 with Bullet's gravity on
// every link the gears move, i.e. tau_g = s' G is the torque Bullet's gravity puts on the coordinate.
TEST(RodMimic, SettlesWhereTheSpringBalancesTheFollowersGravity) {
  const RodSpec s = spec_of({"gravity_compensation.enabled=false", "controller.pd.b=0.005", "reference.type=\"constant\"",
                             "sim.duration_s=1.0"});
  RodCaseSim sim(s, s.cases[0], load_rod_model(s, 0.05), 1);
  while (!sim.done()) sim.step();
  const physics::SingleDofDynamics d =
      physics::single_dof_dynamics(sim.model(), Eigen::Isometry3d::Identity(), {0.0, 0.0, -9.81}, {}, kQDes);
  double q = kQDes;  // Newton on k (q_des - q) + tau_g(q) = 0
  for (int i = 0; i < 20; ++i) {
    const double f = kK * (kQDes - q) + d.gravity_torque_Nm(q);
    const double df = -kK + (d.gravity_torque_Nm(q + 1e-7) - d.gravity_torque_Nm(q - 1e-7)) / 2e-7;
    q -= f / df;
  }
  ASSERT_GT(std::abs(q - kQDes), 0.01);  // gravity deflects it measurably
  EXPECT_NEAR(sim.q_rad(), q, 0.01 * std::abs(q - kQDes));
}

}  // namespace
}  // namespace phd::exp
