// SPDX-License-Identifier: BSD-3-Clause
// Published-model details (issue 15 §3): placeholder inertias, unphysical tensors and their repair,
// Collada up axis and units, zero STL normals, package:// and file:// lookup, Git LFS pointers, and the
// one-joint lock of a many-joint model (§1).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <Eigen/Eigenvalues>
#include <filesystem>
#include <fstream>

#include "physics/errors.h"
#include "physics/kinematics.h"
#include "physics/mjcf.h"
#include "physics/robot_model.h"
#include "physics/single_dof.h"
#include "test_util.h"
#include "tests/physics/byo_models.h"

namespace phd::physics {
namespace {

namespace fs = std::filesystem;

// A fresh folder of this process for one test's files.
fs::path folder(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("phdlab_byo-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

UrdfLoadOptions fixed() {
  UrdfLoadOptions o;
  o.fixed_base = true;
  o.repair_key = "robot.repair_inertia";
  return o;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(ByoUrdf, PlaceholderInertiaOfNeverSimulatedLinksIsNotValidated) {
  const fs::path d = folder("placeholder");
  write(d / "arm.urdf", test::byo::arm6_urdf());
  // world and base are welded to the fixed base: their (unphysical) placeholders are not looked at.
  const RobotModel m = load_urdf((d / "arm.urdf").string(), fixed());
  EXPECT_EQ(m.num_dofs, 8);
  EXPECT_TRUE(m.warnings.empty());
  // A floating base simulates the root: the same placeholder is then refused, with the values and the key.
  UrdfLoadOptions floating;  // the default: every link simulated
  floating.repair_key = "robot.repair_inertia";
  const std::string e = message_of([&] { load_urdf((d / "arm.urdf").string(), floating); });
  for (const char* part : {"arm.urdf", "link 'world'", "ixx=0.0001", "ixy=0.0001", "triangle inequality",
                           "robot.repair_inertia = true"}) {
    EXPECT_NE(e.find(part), std::string::npos) << part << " not in: " << e;
  }
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(ByoUrdf, UnphysicalInertiaOfAMovingLinkIsRepairedOnRequestWithAWarning) {
  const fs::path d = folder("repair");
  // l1's tensor: all six entries 1e-4 (eigenvalues 3e-4, 0, 0), as on the published DRACO's hips.
  std::string urdf = test::byo::arm6_urdf();
  const std::string good = urdf.substr(urdf.find("<link name=\"l1\">"));
  const std::string l1_inertia = good.substr(good.find("<inertia "), good.find("/>", good.find("<inertia ")) + 2 - good.find("<inertia "));
  urdf.replace(urdf.find(l1_inertia), l1_inertia.size(), R"(<inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="1e-4" ixz="1e-4" iyz="1e-4"/>)");
  write(d / "arm.urdf", urdf);
  const std::string e = message_of([&] { load_urdf((d / "arm.urdf").string(), fixed()); });
  EXPECT_NE(e.find("link 'l1'"), std::string::npos) << e;
  EXPECT_NE(e.find("robot.repair_inertia"), std::string::npos) << e;
  UrdfLoadOptions repair = fixed();
  repair.repair_inertia = true;
  const RobotModel m = load_urdf((d / "arm.urdf").string(), repair);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("link 'l1'"), std::string::npos) << m.warnings[0];
  const Eigen::Vector3d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.links[m.link_index("l1")].inertial.inertia_kgm2).eigenvalues();
  // The projection of (0, 0, 3e-4) onto the triangle inequality: (1e-4, 1e-4, 2e-4), a flat disc.
  // (just inside it: the repair keeps a relative 1e-7 margin)
  EXPECT_NEAR(ev(0), 1e-4, 1e-10);
  EXPECT_NEAR(ev(1), 1e-4, 1e-10);
  EXPECT_NEAR(ev(2), 2e-4, 1e-10);
  EXPECT_GT(ev(0) + ev(1), ev(2));
}

TEST(ByoUrdf, NearestPhysicalInertiaKeepsPhysicalTensorsAndAxes) {
  const Eigen::Matrix3d ok = Eigen::Vector3d(0.1, 0.2, 0.25).asDiagonal();
  EXPECT_TRUE(nearest_physical_inertia(ok).isApprox(ok, 1e-14));
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d bad = rot * Eigen::Vector3d(-0.01, 0.1, 0.5).asDiagonal() * rot.transpose();
  const Eigen::Matrix3d fixed = nearest_physical_inertia(bad);
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(fixed).eigenvalues();
  EXPECT_GE(ev(0), -1e-15);
  EXPECT_LE(ev(2), ev(0) + ev(1) + 1e-12);
  // Same principal axes: the largest moment stays about rot's z.
  EXPECT_NEAR((fixed * rot.col(2)).normalized().dot(rot.col(2)), 1.0, 1e-12);
}

TEST(ByoUrdf, ColladaZUpAndYUpFilesOfOneShapeHaveTheSameBoundsInTheWorld) {
  const fs::path d = folder("collada");
  const Eigen::Vector3d lo(0.0, 0.0, 0.0), hi(0.1, 0.2, 0.4);
  write(d / "z_up.dae", test::byo::collada_box(lo, hi, "Z_UP", 1.0));
  write(d / "y_up_cm.dae", test::byo::collada_box(lo, hi, "Y_UP", 0.01));  // centimetres
  for (const char* name : {"z_up.dae", "y_up_cm.dae"}) {
    SCOPED_TRACE(name);
    const auto mesh = load_mesh((d / name).string());
    EXPECT_TRUE(mesh->bounds.min().isApprox(lo.cast<float>(), 1e-5f) || mesh->bounds.min().norm() < 1e-6f)
        << mesh->bounds.min().transpose();
    EXPECT_TRUE(mesh->bounds.max().isApprox(hi.cast<float>(), 1e-5f)) << mesh->bounds.max().transpose();
  }
}

TEST(ByoUrdf, ZeroStlNormalsAreComputedOutward) {
  const fs::path d = folder("stl");
  write(d / "zero.stl", test::byo::stl_box({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}, true));
  const auto mesh = load_mesh((d / "zero.stl").string());
  size_t checked = 0;
  for (const auto& part : mesh->parts) {
    for (size_t v = 0; v < part.positions.size(); ++v) {
      EXPECT_NEAR(part.normals[v].norm(), 1.0f, 1e-5f);
      EXPECT_GT(part.normals[v].dot(part.positions[v]), 0.0f) << "normal points inward at vertex " << v;
      ++checked;
    }
  }
  EXPECT_GE(checked, 8u);
}

TEST(ByoUrdf, GitLfsPointerIsSaidToBeOne) {
  const fs::path d = folder("lfs");
  write(d / "meshes" / "hand.stl",
        "version https://git-lfs.github.com/spec/v1\noid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\nsize 12345\n");
  write(d / "arm.urdf", test::byo::arm6_urdf(R"(<visual><geometry><mesh filename="meshes/hand.stl"/></geometry></visual>)"));
  UrdfLoadOptions no_meshes = fixed();
  no_meshes.load_meshes = false;  // checked even when the meshes are not read
  const std::string e = message_of([&] { load_urdf((d / "arm.urdf").string(), no_meshes); });
  EXPECT_NE(e.find("Git LFS pointer, not the mesh: fetch the LFS object"), std::string::npos) << e;
  EXPECT_NE(e.find("link 'hand'"), std::string::npos) << e;
}

TEST(ByoUrdf, PackageUrisResolveInRosAndExampleRobotDataLayouts) {
  const fs::path d = folder("packages");
  const std::string stl = test::byo::stl_box({0, 0, 0}, {0.01, 0.01, 0.01}, false);
  const std::string visual = R"(<visual><geometry><mesh filename="package://%s"/></geometry></visual>)";
  auto urdf_with = [&](const std::string& uri) {
    std::string v = visual;
    v.replace(v.find("%s"), 2, uri);
    return test::byo::arm6_urdf(v);
  };
  // ROS: <ws>/src/arm_description/{package.xml, urdf/arm.urdf, meshes/hand.stl}; the folder is not named
  // after the package, package.xml names it.
  const fs::path ros = d / "ws" / "src" / "arm_desc_folder";
  write(ros / "package.xml", "<package format=\"2\">\n  <name>arm_description</name>\n</package>\n");
  write(ros / "meshes" / "visual" / "hand.stl", stl);
  write(ros / "urdf" / "arm.urdf", urdf_with("arm_description/meshes/visual/hand.stl"));
  const RobotModel ros_model = load_urdf((ros / "urdf" / "arm.urdf").string(), fixed());
  EXPECT_EQ(fs::path(ros_model.links[ros_model.link_index("hand")].visuals[0].geometry.mesh_path),
            (ros / "meshes" / "visual" / "hand.stl").lexically_normal());
  // example-robot-data: <repo>/{package.xml naming example-robot-data, robots/arm_description/urdf/arm.urdf},
  // URIs package://example-robot-data/robots/arm_description/meshes/....
  const fs::path erd = d / "erd-checkout";
  write(erd / "package.xml", "<?xml version=\"1.0\"?>\n<package format=\"3\"><name>example-robot-data</name></package>\n");
  write(erd / "robots" / "arm_description" / "meshes" / "hand.stl", stl);
  write(erd / "robots" / "arm_description" / "urdf" / "arm.urdf",
        urdf_with("example-robot-data/robots/arm_description/meshes/hand.stl"));
  EXPECT_NO_THROW(load_urdf((erd / "robots" / "arm_description" / "urdf" / "arm.urdf").string(), fixed()));
  // A package elsewhere: found through the search path (option, then $PHDLAB_PACKAGE_PATH, $ROS_PACKAGE_PATH).
  const fs::path lone = d / "lone";
  write(lone / "arm.urdf", urdf_with("arm_description/meshes/visual/hand.stl"));
  const std::string e = message_of([&] { load_urdf((lone / "arm.urdf").string(), fixed()); });
  EXPECT_NE(e.find("not found (looked in"), std::string::npos) << e;
  EXPECT_NE(e.find((lone / "meshes/visual/hand.stl").string()), std::string::npos) << e;
  EXPECT_NE(e.find("PHDLAB_PACKAGE_PATH"), std::string::npos) << e;
  UrdfLoadOptions with_path = fixed();
  with_path.package_path = {(d / "ws" / "src").string()};
  EXPECT_NO_THROW(load_urdf((lone / "arm.urdf").string(), with_path));
  for (const char* variable : {"PHDLAB_PACKAGE_PATH", "ROS_PACKAGE_PATH"}) {
    SCOPED_TRACE(variable);
    ::setenv(variable, ("/nonexistent:" + (d / "ws" / "src").string()).c_str(), 1);
    EXPECT_NO_THROW(load_urdf((lone / "arm.urdf").string(), fixed()));
    ::unsetenv(variable);
  }
}

TEST(ByoUrdf, RelativeFileUriIsBesideTheUrdf) {
  const fs::path d = folder("file_uri");
  write(d / "robot" / "meshes" / "hand.stl", test::byo::stl_box({0, 0, 0}, {0.01, 0.01, 0.01}, false));
  write(d / "robot" / "arm.urdf",
        test::byo::arm6_urdf(R"(<visual><geometry><mesh filename="file://meshes/hand.stl"/></geometry></visual>)"));
  const RobotModel m = load_urdf((d / "robot" / "arm.urdf").string(), fixed());  // whatever the working directory
  EXPECT_EQ(fs::path(m.links[m.link_index("hand")].visuals[0].geometry.mesh_path),
            (d / "robot" / "meshes" / "hand.stl").lexically_normal());
}

TEST(ByoUrdf, MimicJointsAreRead) {
  const fs::path d = folder("mimic");
  write(d / "arm.urdf", test::byo::arm6_urdf());
  const RobotModel m = load_urdf((d / "arm.urdf").string(), fixed());
  const Joint& f2 = m.joints[m.joint_index("finger_joint2")];
  EXPECT_EQ(f2.mimic_joint, "finger_joint1");
  EXPECT_DOUBLE_EQ(f2.mimic_multiplier, 1.0);
  EXPECT_TRUE(m.joints[m.joint_index("finger_joint1")].mimic_joint.empty());
}

// Locking every joint but one: forward kinematics of the locked model at q = 0 is the full model's at the
// locked positions, and the closed-form dynamics see one rigid body.
TEST(ByoUrdf, LockedModelHasOneDofAndTheFullModelsKinematics) {
  const fs::path d = folder("lock");
  write(d / "arm.urdf", test::byo::arm6_urdf());
  const RobotModel full = load_urdf((d / "arm.urdf").string(), fixed());
  Eigen::VectorXd q(full.num_dofs);
  q << 0.3, 0.0, -0.5, 1.1, -0.4, 0.7, 0.02, 0.02;  // j1..j6, fingers (the mimic follows finger_joint1)
  std::vector<double> locked(full.joints.size(), 0.0);
  for (int dof = 0; dof < full.num_dofs; ++dof) locked[full.dof_joints[dof]] = q[dof];
  const int moving = full.joint_index("j2");
  const RobotModel one = lock_all_joints_but(full, moving, locked);
  ASSERT_EQ(one.num_dofs, 1);
  EXPECT_EQ(one.dof_joints[0], moving);
  std::vector<Eigen::Isometry3d> a, b;
  for (double q2 : {0.0, 0.8}) {
    q[full.joints[moving].dof_index] = q2;
    forward_kinematics(full, Eigen::Isometry3d::Identity(), q, a);
    forward_kinematics(one, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Constant(1, q2), b);
    for (size_t l = 0; l < a.size(); ++l) EXPECT_TRUE(a[l].isApprox(b[l], 1e-12)) << full.links[l].name << " q2 " << q2;
  }
  const SingleDofDynamics dyn = single_dof_dynamics(one, Eigen::Isometry3d::Identity(), {0, 0, -9.81});
  double moving_mass = 0.0;
  for (const char* l : {"l2", "l3", "l4", "l5", "l6", "hand", "finger1", "finger2"}) moving_mass += full.links[full.link_index(l)].inertial.mass_kg;
  EXPECT_NEAR(dyn.mass_kg, moving_mass, 1e-12);
}

TEST(ByoUrdf, UndefinedMaterialNameIsAWarning) {
  const fs::path d = folder("material");
  write(d / "arm.urdf",
        test::byo::arm6_urdf(R"(<visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="LightGrey"/></visual>)"));
  const RobotModel m = load_urdf((d / "arm.urdf").string(), fixed());
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("material 'LightGrey' is defined nowhere"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("link 'hand'"), std::string::npos) << m.warnings[0];
  EXPECT_FALSE(m.links[m.link_index("hand")].visuals[0].has_color);
}

// MuJoCo names its world body "world" and the writer names the free joint "root": a URDF's link `world`
// and joint `root` are renamed in the generated model, never refused.
TEST(ByoUrdf, ReservedNamesAreRenamedInTheMjcf) {
  const fs::path d = folder("mjcf");
  write(d / "w.urdf", std::string(R"(<robot name="w"><link name="world">)") + test::byo::box_inertial(1, 0.1, 0.1, 0.1, "0 0 0") +
                          R"(</link><link name="world_urdf">)" + test::byo::box_inertial(1, 0.1, 0.1, 0.1, "0 0 0") +
                          R"(</link><joint name="root" type="revolute"><parent link="world"/><child link="world_urdf"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)");
  const RobotModel m = load_urdf((d / "w.urdf").string());
  EXPECT_EQ(mjcf_body_name(m, 0), "world_urdf_");  // "world_urdf" is the other link's
  EXPECT_EQ(mjcf_body_name(m, 1), "world_urdf");
  EXPECT_EQ(mjcf_joint_name(m, 0), "root_urdf");
  const std::string xml = write_mjcf(m, MjcfSpec{});
  EXPECT_NE(xml.find("<body name=\"world_urdf_\""), std::string::npos) << xml;
  EXPECT_EQ(xml.find("<body name=\"world\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("<joint name=\"root_urdf\""), std::string::npos) << xml;
}

}  // namespace
}  // namespace phd::physics
