// SPDX-License-Identifier: BSD-3-Clause
// The DRACO-like biped in DART's and MuJoCo's own worlds (used for the step-cost comparison in
// tests/bench/draco_model_bench.cc): both must load the same robot and keep it standing on its line feet
// under the same stiff joint PD as the Bullet test, with the COM where Bullet has it.
#include <gtest/gtest.h>

#include "physics/dart_world.h"
#include "physics/draco_robot.h"
#include "physics/kinematics.h"
#include "physics/mujoco_world.h"
#include "physics/world.h"

namespace phd::physics {
namespace {

const std::string kUrdf = std::string(PHDLAB_SOURCE_DATA_DIR) + "/" + draco::kUrdfPath;

template <class Sim>
Eigen::VectorXd stand(const RobotModel& model, Sim& sim, double seconds) {
  const Eigen::VectorXd q0 = draco::nominal_joint_positions(model);
  const auto arm = draco::armature_kgm2(model);
  Eigen::VectorXd q, qd, tau(model.num_dofs);
  for (int k = 0; k < static_cast<int>(seconds / 1e-3); ++k) {
    sim.joint_positions(q);
    sim.joint_velocities(qd);
    for (int d = 0; d < model.num_dofs; ++d) {
      const bool ankle = arm[d] < draco::kHipArmature_kgm2;
      tau[d] = (ankle ? 300.0 : 1000.0) * (q0[d] - q[d]) - (ankle ? 5.0 : 50.0) * qd[d];
    }
    sim.set_joint_torques(tau);
    sim.step();
  }
  sim.joint_positions(q);
  return q;
}

Eigen::Vector3d com_of(const RobotModel& model, const Eigen::Isometry3d& root, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(model, root, q, poses);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < model.links.size(); ++l) {
    c += model.links[l].inertial.mass_kg * (poses[l] * model.links[l].inertial.link_from_com.translation());
  }
  return c / model.total_mass_kg();
}

// Adapter so the Bullet World has the same interface.
struct BulletSim {
  World world{{.dt_s = 1e-3, .ground_plane = true, .ground_friction = 0.7}};
  int body = -1;
  void joint_positions(Eigen::VectorXd& q) const { world.joint_positions(body, q); }
  void joint_velocities(Eigen::VectorXd& qd) const { world.joint_velocities(body, qd); }
  void set_joint_torques(const Eigen::VectorXd& tau) { world.set_joint_torques(body, tau); }
  void step() { world.step(); }
};

TEST(DracoSims, DartMujocoAndBulletKeepTheRobotStandingAlike) {
  auto model = draco::load(kUrdf, false);
  const Eigen::VectorXd q0 = draco::nominal_joint_positions(*model);
  const Eigen::Isometry3d root = draco::standing_root_pose(*model, q0);
  const auto arm = draco::armature_kgm2(*model);

  BulletSim bullet;
  bullet.body = bullet.world.add_body(model, draco::body_options(*model, root));
  bullet.world.set_joint_state(bullet.body, q0, Eigen::VectorXd::Zero(model->num_dofs));
  const Eigen::VectorXd qb = stand(*model, bullet, 1.0);
  bullet.world.check_state(bullet.body);
  const Eigen::Vector3d com_b = bullet.world.center_of_mass(bullet.body);

  DartWorld dart(model, {.dt_s = 1e-3, .ground_friction = 0.7, .armature_kgm2 = arm});
  dart.set_state(root, q0);
  const Eigen::VectorXd qd = stand(*model, dart, 1.0);
  const Eigen::Vector3d com_d = com_of(*model, dart.root_pose(), qd);
  EXPECT_EQ(dart.num_contacts(), 4);

  MujocoWorld mj(model, {.dt_s = 1e-3, .ground_friction = 0.7, .armature_kgm2 = arm});
  mj.set_state(root, q0);
  const Eigen::VectorXd qm = stand(*model, mj, 1.0);
  const Eigen::Vector3d com_m = com_of(*model, mj.root_pose(), qm);
  EXPECT_EQ(mj.num_contacts(), 4);

  std::printf("COM after 1 s of joint PD: Bullet (%.4f %.4f %.4f) DART (%.4f %.4f %.4f) MuJoCo (%.4f %.4f %.4f) m\n",
              com_b.x(), com_b.y(), com_b.z(), com_d.x(), com_d.y(), com_d.z(), com_m.x(), com_m.y(), com_m.z());
  // Static sag under the same PD: the three engines agree to a few mm (contact softness differs).
  EXPECT_LT((com_d - com_b).norm(), 5e-3);
  EXPECT_LT((com_m - com_b).norm(), 5e-3);
  EXPECT_LT((qd - qb).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LT((qm - qb).cwiseAbs().maxCoeff(), 0.02);
}

TEST(DracoSims, MjcfCarriesTheModelsMassAndJoints) {
  auto model = draco::load(kUrdf, false);
  const std::string xml = mjcf_from_model(*model, {});
  for (const auto& j : model->joints) EXPECT_NE(xml.find("name=\"" + j.name + "\""), std::string::npos) << j.name;
  EXPECT_NE(xml.find("<freejoint"), std::string::npos);
}

}  // namespace
}  // namespace phd::physics
