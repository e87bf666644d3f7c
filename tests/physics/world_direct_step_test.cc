// SPDX-License-Identifier: BSD-3-Clause
// World's direct step (a contact-free step run on the btMultiBody without btMultiBodyDynamicsWorld's
// collision, island and solver stages) against the dynamics world itself: the same bits, step after
// step, and the world whenever a contact or a constraint row is possible.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <random>

#include "physics/world.h"
#include "test_util.h"

namespace phd::physics {
namespace {

using test::source_path;
using test::test_data;

std::shared_ptr<const RobotModel> rod(double tip_kg) {
  UrdfLoadOptions opt;
  opt.link_mass_kg["tip"] = tip_kg;
  return std::make_shared<const RobotModel>(load_urdf(source_path("assets/rod/rod.urdf"), opt));
}

// Two worlds fed the same inputs: `direct` may step directly, `full` always goes through Bullet's world.
struct Pair {
  Pair(const WorldOptions& options, std::shared_ptr<const RobotModel> model, const BodyOptions& bo)
      : direct(with_direct(options, true)), full(with_direct(options, false)) {
    direct.add_body(model, bo);
    full.add_body(model, bo);
  }
  static WorldOptions with_direct(WorldOptions o, bool on) {
    o.direct_steps = on;
    return o;
  }
  void step(const Eigen::VectorXd& tau) {
    direct.set_joint_torques(0, tau);
    full.set_joint_torques(0, tau);
    direct.step();
    full.step();
  }
  World direct, full;
};

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Joint state, and for a floating base its pose and velocities, equal bit for bit.
void expect_same_state(World& a, World& b, bool floating, int step) {
  const Eigen::VectorXd qa = a.joint_positions(0), qb = b.joint_positions(0);
  const Eigen::VectorXd va = a.joint_velocities(0), vb = b.joint_velocities(0);
  for (int d = 0; d < qa.size(); ++d) {
    ASSERT_EQ(bits(qa[d]), bits(qb[d])) << "q[" << d << "] at step " << step;
    ASSERT_EQ(bits(va[d]), bits(vb[d])) << "qd[" << d << "] at step " << step;
  }
  if (!floating) return;
  const Eigen::Isometry3d pa = a.root_pose(0), pb = b.root_pose(0);
  const Eigen::Vector3d la = a.root_linear_velocity(0), lb = b.root_linear_velocity(0);
  const Eigen::Vector3d wa = a.root_angular_velocity(0), wb = b.root_angular_velocity(0);
  for (int i = 0; i < 16; ++i) ASSERT_EQ(bits(pa.matrix().data()[i]), bits(pb.matrix().data()[i])) << "pose at step " << step;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(bits(la[i]), bits(lb[i])) << "v at step " << step;
    ASSERT_EQ(bits(wa[i]), bits(wb[i])) << "w at step " << step;
  }
}

// The controlled rod with its URDF joint limit (+-2.5 rad): a PD law and a chirp-like torque, then a
// drive into the upper limit (the limit's rows: world steps) and back, a state set midway.
TEST(WorldDirectStep, ControlledRodMatchesTheDynamicsWorldBitForBit) {
  BodyOptions bo;
  bo.collisions = false;
  Pair p({.dt_s = 1e-3}, rod(0.66), bo);
  Eigen::VectorXd tau(1);
  for (int i = 0; i < 3000; ++i) {
    const double t = i * 1e-3;
    const double q = p.direct.joint_positions(0)[0], qd = p.direct.joint_velocities(0)[0];
    double drive = 3.97 + 0.3 * std::sin(2.0 * M_PI * (0.5 + 2.0 * t) * t);  // gravity held, chirp on top
    if (i >= 1000 && i < 1600) drive += 60.0;                                // into the upper limit
    tau[0] = -20.0 * q - 0.5 * qd + drive;
    if (i == 2000) {  // a state set between steps
      const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(1, 0.3), qd0 = Eigen::VectorXd::Constant(1, -1.0);
      p.direct.set_joint_state(0, q0, qd0);
      p.full.set_joint_state(0, q0, qd0);
    }
    p.step(tau);
    expect_same_state(p.direct, p.full, false, i);
  }
  EXPECT_GT(p.direct.direct_steps(), 2000);  // both paths ran
  EXPECT_LT(p.direct.direct_steps(), 3000);
  EXPECT_EQ(p.full.direct_steps(), 0);
}

// A floating three-joint chain (revolute and prismatic limits, a continuous joint, armature) without
// colliders, random torques and a push: base pose and velocities too.
TEST(WorldDirectStep, FloatingChainMatchesTheDynamicsWorldBitForBit) {
  auto model = std::make_shared<const RobotModel>(load_urdf(test_data("physics/data/chain3.urdf")));
  BodyOptions bo;
  bo.fixed_base = false;
  bo.collisions = false;
  bo.armature_kgm2 = {0.01, 0.02, 0.005};
  bo.world_from_root.translation() << 0.0, 0.0, 2.0;
  Pair p({.dt_s = 1e-3}, model, bo);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.5);
  Eigen::VectorXd tau(model->num_dofs);
  for (int i = 0; i < 1000; ++i) {
    for (int d = 0; d < tau.size(); ++d) tau[d] = n(rng);
    if (i % 100 == 0) {
      const Eigen::Vector3d f(n(rng), n(rng), 5.0), at(0.1, 0.0, 2.0);
      p.direct.add_external_force(0, 1, f, at);
      p.full.add_external_force(0, 1, f, at);
    }
    p.step(tau);
    expect_same_state(p.direct, p.full, true, i);
  }
  EXPECT_GT(p.direct.direct_steps(), 0);
}

// What can make a contact or a constraint row every step keeps the dynamics world.
TEST(WorldDirectStep, CollisionShapesAndSwitchedOffKeepTheWorld) {
  BodyOptions with_shapes;  // the rod's URDF has collision shapes
  World a({.dt_s = 1e-3});
  a.add_body(rod(0.66), with_shapes);
  World b({.dt_s = 1e-3, .direct_steps = false});
  BodyOptions no_shapes;
  no_shapes.collisions = false;
  b.add_body(rod(0.66), no_shapes);
  for (int i = 0; i < 10; ++i) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.direct_steps(), 0);
  EXPECT_EQ(b.direct_steps(), 0);

  // URDF joint friction: a velocity motor, one row every step.
  std::ifstream f(source_path("assets/rod/rod.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string from = "friction=\"0\"";
  urdf.replace(urdf.find(from), from.size(), "friction=\"0.5\"");
  for (size_t at; (at = urdf.find("\"meshes/")) != std::string::npos;) urdf.replace(at + 1, 7, source_path("assets/rod/meshes/"));
  World c({.dt_s = 1e-3});
  c.add_body(std::make_shared<const RobotModel>(load_urdf(test::write_temp("rod_friction.urdf", urdf))), no_shapes);
  for (int i = 0; i < 10; ++i) c.step();
  EXPECT_EQ(c.direct_steps(), 0);
}

}  // namespace
}  // namespace phd::physics
