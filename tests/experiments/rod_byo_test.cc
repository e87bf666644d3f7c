// SPDX-License-Identifier: BSD-3-Clause
// The rod experiment on one joint of a many-joint model (issue 15 §1): the joint chosen by name, the others
// locked (a <mimic> finger with its master), and Bullet on the locked model agreeing with the closed form.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "experiments/config.h"
#include "experiments/rod_session.h"
#include "experiments/rod_spec.h"
#include "physics/errors.h"
#include "tests/physics/byo_models.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

std::string arm_file() {
  static const std::string path = [] {
    const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_rod_byo-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "arm.urdf") << test::byo::arm6_urdf();
    return (d / "arm.urdf").string();
  }();
  return path;
}

RodSpec spec_of(const std::string& robot_lines, const std::vector<std::string>& overrides = {}) {
  Config c = Config::load_string("kind = \"rod\"\n[sim]\nduration_s = 1.0\n[robot]\nurdf = \"" + arm_file() +
                                     "\"\ntip_link = \"hand\"\ntip_masses_kg = [0.5]\n" + robot_lines +
                                     "[reference]\ntype = \"step\"\nq_des_rad = 0.2\nstep_rad = 0.3\nstep_time_s = 0.1\n"
                                     "[excitation]\ntype = \"none\"\n[controller.pd]\nk = 40.0\nb = 1.0\n",
                                 "/tmp/arm_rod.toml", overrides);
  return read_rod_spec(c);
}

TEST(RodByo, OneJointMovesTheOthersAreLockedWithTheirMimics) {
  const RodSpec s = spec_of("joint = \"j2\"\nlocked_positions_rad = { j1 = 0.5, finger_joint1 = 0.03 }\n");
  EXPECT_EQ(s.joint, "j2");
  EXPECT_EQ(s.locked_positions_rad.at("j1"), 0.5);
  EXPECT_EQ(s.locked_positions_rad.at("j3"), -0.1);  // 0 clamped into [-2.5, -0.1]
  EXPECT_EQ(s.locked_positions_rad.at("j4"), 0.0);
  EXPECT_EQ(s.locked_positions_rad.at("finger_joint2"), 0.03);  // follows finger_joint1
  const auto model = load_rod_model(s, 0.5);
  EXPECT_EQ(model->num_dofs, 1);
  EXPECT_EQ(model->joints[model->dof_joints[0]].name, "j2");
}

// The locked arm is one rigid body on j2: Bullet's multibody and the RK4 closed form give the same motion.
TEST(RodByo, BulletOnTheLockedModelAgreesWithTheClosedForm) {
  double q_end[2] = {0, 0};
  for (int engine = 0; engine < 2; ++engine) {
    const RodSpec s = spec_of("joint = \"j2\"\n", {engine ? "sim.engine=\"rk4\"" : "sim.engine=\"bullet\""});
    RodCaseSim sim(s, s.cases[0], load_rod_model(s, s.cases[0].tip_mass_kg), 1);
    while (!sim.done()) sim.step();
    q_end[engine] = sim.q_rad();
  }
  EXPECT_GT(std::abs(q_end[0] - 0.2), 0.05);  // it moved after the step
  EXPECT_NEAR(q_end[0], q_end[1], 2e-3);
}

TEST(RodByo, ManyJointsWithoutRobotJointIsRefusedListingThem) {
  try {
    spec_of("");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("robot.joint"), std::string::npos) << m;
    EXPECT_NE(m.find("j1, j2, j3, j4, j5, j6, finger_joint1, finger_joint2"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace phd::exp
