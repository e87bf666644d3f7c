// SPDX-License-Identifier: BSD-3-Clause
// World::set_link_mass: a link's mass changed in a running world equals a world built from the model
// loaded with that mass (UrdfLoadOptions::link_mass_kg), and bad changes are refused.
#include <gtest/gtest.h>

#include <stdexcept>

#include "physics/world.h"
#include "test_util.h"

namespace phd::physics {
namespace {

std::shared_ptr<const RobotModel> chain(const std::map<std::string, double>& masses = {}) {
  UrdfLoadOptions opt;
  opt.link_mass_kg = masses;
  return std::make_shared<const RobotModel>(load_urdf(test::test_data("physics/data/chain3.urdf"), opt));
}

int add(World& w, const std::shared_ptr<const RobotModel>& m, bool fixed) {
  BodyOptions bo;
  bo.fixed_base = fixed;
  bo.collisions = false;
  const int b = w.add_body(m, bo);
  Eigen::VectorXd q(3), qd(3);
  q << 0.7, 0.1, -0.5;
  qd << 0.3, -0.2, 1.0;
  w.set_joint_state(b, q, qd);
  return b;
}

TEST(WorldLinkMass, AChangedMassMovesAsTheModelLoadedWithIt) {
  for (bool fixed : {true, false}) {
    std::map<std::string, double> heavier{{"l3", 1.7}};
    if (!fixed) heavier["base"] = 5.0;
    World changed({}), loaded({});
    const int a = add(changed, chain(), fixed), b = add(loaded, chain(heavier), fixed);
    for (const auto& [link, mass] : heavier) changed.set_link_mass(a, changed.model(a).link_index(link), mass);
    EXPECT_EQ(changed.model(a).links[changed.model(a).link_index("l3")].inertial.mass_kg, 1.7);
    EXPECT_LT((changed.center_of_mass(a) - loaded.center_of_mass(b)).norm(), 1e-12);
    for (int i = 0; i < 500; ++i) {
      changed.step();
      loaded.step();
    }
    EXPECT_LT((changed.joint_positions(a) - loaded.joint_positions(b)).cwiseAbs().maxCoeff(), 1e-9) << fixed;
    EXPECT_LT((changed.root_pose(a).translation() - loaded.root_pose(b).translation()).norm(), 1e-9) << fixed;
    // ... and differently from the nominal one: the change is seen by the dynamics.
    World nominal({});
    const int c = add(nominal, chain(), fixed);
    for (int i = 0; i < 500; ++i) nominal.step();
    EXPECT_GT((changed.joint_positions(a) - nominal.joint_positions(c)).cwiseAbs().maxCoeff(), 1e-3) << fixed;
  }
}

TEST(WorldLinkMass, TheStateIsKeptAcrossTheChange) {
  World w({});
  const int b = add(w, chain(), false);
  for (int i = 0; i < 100; ++i) w.step();
  const Eigen::VectorXd q = w.joint_positions(b), qd = w.joint_velocities(b);
  const Eigen::Isometry3d root = w.root_pose(b);
  w.set_link_mass(b, w.model(b).link_index("l3"), 2.0);
  EXPECT_EQ(w.joint_positions(b), q);
  EXPECT_EQ(w.joint_velocities(b), qd);
  EXPECT_TRUE(w.root_pose(b).isApprox(root, 0.0));
}

TEST(WorldLinkMass, BadChangesAreRefused) {
  World w({});
  const int b = add(w, chain(), false);
  EXPECT_THROW(w.set_link_mass(b, 99, 1.0), std::invalid_argument);
  EXPECT_THROW(w.set_link_mass(b, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(w.set_link_mass(b, 1, std::nan("")), std::invalid_argument);
  // l1 shares its Bullet body with l1_tool (fixed joint): their centre of mass would move.
  try {
    w.set_link_mass(b, w.model(b).link_index("l1"), 3.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'l1'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fixed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace phd::physics
