// SPDX-License-Identifier: BSD-3-Clause
// The biped layout (physics/draco_robot.h) on a URDF that is not the shipped one: other names, pitched
// ankle frames, box feet (tests/physics/other_biped.h); the feet from collision geometry; layouts that do
// not fit and stances outside the joint limits refused.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "physics/kinematics.h"
#include "tests/physics/other_biped.h"
#include "tests/physics/test_util.h"

namespace phd::physics {
namespace {

using test::source_path;
using test::write_temp;

std::string shipped_text() {
  std::ifstream f(source_path(draco::kUrdfPath));
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

draco::LayoutSpec other_spec() {
  draco::LayoutSpec s;
  const auto& n = test::other_biped_names();
  for (int side : {draco::kLeft, draco::kRight}) {
    const std::string p = side == draco::kLeft ? "l_" : "r_";
    for (int r = 0; r < draco::kLegJoints; ++r) s.joints[side][r] = n.at(p + draco::joint_roles()[r]);
    s.feet[side] = {n.at(p + "foot"), std::nullopt, std::nullopt, std::nullopt};
  }
  s.torso = n.at("torso");
  return s;
}

std::string expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return "";
}

RobotModel load_text(const std::string& name, const std::string& text) {
  UrdfLoadOptions opt;
  opt.load_meshes = false;
  return load_urdf(write_temp(name, text), opt);
}

TEST(DracoLayout, FeetFromTheCollisionBoxAreTheShippedToeAndHeel) {
  const RobotModel m = load_text("other_biped.urdf", test::other_biped_urdf(shipped_text(), source_path("assets/draco")));
  const draco::Layout l = draco::resolve_layout(m, other_spec());
  for (int side : {draco::kLeft, draco::kRight}) {
    const draco::Foot& f = l.feet[side];
    EXPECT_LT((f.toe_m - Eigen::Vector3d(0.08, 0.0, -0.074)).norm(), 1e-12) << f.toe_m.transpose();
    EXPECT_LT((f.heel_m - Eigen::Vector3d(-0.05, 0.0, -0.074)).norm(), 1e-12) << f.heel_m.transpose();
    EXPECT_TRUE(f.link_from_sole.linear().isIdentity(1e-12));
    EXPECT_LT((f.link_from_sole.translation() - Eigen::Vector3d(0.015, 0.0, -0.074)).norm(), 1e-12);
  }
}

// The shipped file's explicit feet are what its collision spheres give.
TEST(DracoLayout, ShippedFeetFromTheirCollisionSpheresAreTheShippedOnes) {
  const auto m = draco::load(source_path(draco::kUrdfPath), false);
  draco::LayoutSpec s;
  for (auto& f : s.feet) f.toe_m = f.heel_m = f.sole_normal = std::nullopt;
  const draco::Layout l = draco::resolve_layout(*m, s);
  for (int side : {draco::kLeft, draco::kRight}) {
    const draco::Foot& f = l.feet[side];
    const draco::Foot& ref = draco::shipped_layout().feet[side];
    EXPECT_LT((f.toe_m - ref.toe_m).norm(), 1e-15) << f.toe_m.transpose();
    EXPECT_LT((f.heel_m - ref.heel_m).norm(), 1e-15) << f.heel_m.transpose();
    EXPECT_TRUE(f.link_from_sole.isApprox(ref.link_from_sole, 1e-14));
  }
}

// The same physical robot under other names and pitched ankle frames stands as the shipped one: same hip
// pitch and knee, ankle 1.57 rad further, flat soles, same torso height, COM over the feet.
TEST(DracoLayout, OtherNamesAndPitchedAnklesStandLikeTheShippedBiped) {
  const auto shipped = draco::load(source_path(draco::kUrdfPath), false);
  const Eigen::VectorXd q_ref = draco::nominal_joint_positions(*shipped);
  const RobotModel m = load_text("other_biped.urdf", test::other_biped_urdf(shipped_text(), source_path("assets/draco")));
  const draco::Layout l = draco::resolve_layout(m, other_spec());
  const Eigen::VectorXd q = draco::nominal_joint_positions(m, draco::kNominalKnee_rad, l);
  const std::vector<int> role_ref = draco::role_of_dof(*shipped), role = draco::role_of_dof(m, l);
  for (int side : {draco::kLeft, draco::kRight}) {
    for (int r = 0; r < draco::kLegJoints; ++r) {
      const double a = q[m.joints[m.joint_index(l.joints[side][r])].dof_index];
      const double b = q_ref[shipped->joints[shipped->joint_index(draco::shipped_layout().joints[side][r])].dof_index];
      EXPECT_NEAR(a, b + (r == 4 ? 1.57 : 0.0), 1e-9) << l.joints[side][r];
    }
  }
  const Eigen::Isometry3d root = draco::standing_root_pose(m, q, 0.0, l);
  const Eigen::Isometry3d root_ref = draco::standing_root_pose(*shipped, q_ref);
  EXPECT_NEAR(root.translation().z(), root_ref.translation().z(), 1e-9);
  std::vector<Eigen::Isometry3d> poses;
  forward_kinematics(m, root, q, poses);
  for (const TaskFrameSpec& f : draco::task_frames(l)) {
    const Eigen::Isometry3d x = poses[m.link_index(f.link)] * f.link_from_frame;
    EXPECT_TRUE(x.linear().isIdentity(1e-9)) << f.name << "\n" << x.linear();
    if (f.name != "torso") {
      EXPECT_NEAR(x.translation().z(), 0.0, 1e-9) << f.name;
    }
  }
  EXPECT_NEAR(draco::com_over_feet(m, q, l).x(), 0.0, 1e-9);
  EXPECT_EQ(draco::armature_kgm2(m, l), draco::armature_kgm2(*shipped));
}

// The shipped stance is today's (0, 0, p, 1.6, -(p + 1.6)) per leg bit for bit: Newton takes no step there.
TEST(DracoLayout, ShippedStanceIsTheFrameConventionOneExactly) {
  const auto m = draco::load(source_path(draco::kUrdfPath), false);
  const Eigen::VectorXd q = draco::nominal_joint_positions(*m);
  const auto names = draco::leg_joint_names("l");
  auto at = [&](int k) { return q[m->joints[m->joint_index(names[k])].dof_index]; };
  EXPECT_EQ(at(0), 0.0);
  EXPECT_EQ(at(1), 0.0);
  EXPECT_EQ(at(3), 1.6);
  EXPECT_EQ(at(4), -(at(2) + 1.6));
}

TEST(DracoLayout, FeetFromCylinderAndMeshBounds) {
  const std::string mesh = write_temp("sole_box.obj",
                                      "v -0.05 -0.02 -0.074\nv 0.08 -0.02 -0.074\nv 0.08 0.02 -0.074\nv -0.05 0.02 -0.074\n"
                                      "v -0.05 -0.02 -0.054\nv 0.08 -0.02 -0.054\nv 0.08 0.02 -0.054\nv -0.05 0.02 -0.054\n"
                                      "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
                                      "f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  // Left: a cylinder along x (radius 0.01, from x = -0.05 to 0.08, axis at z = -0.064); right: the mesh.
  std::string text = test::other_biped_urdf(shipped_text(), source_path("assets/draco"));
  const std::string box = "<geometry><box size=\"0.13 0.04 0.02\"/></geometry>";
  const size_t left = text.find(box);
  text.replace(left, box.size(), "<geometry><cylinder radius=\"0.01\" length=\"0.13\"/></geometry>");
  text.replace(text.rfind("<origin xyz=\"0.015 0 -0.064\"/>", left), 30,
               "<origin xyz=\"0.015 0 -0.064\" rpy=\"0 1.5707963267948966 0\"/>");
  const size_t right = text.find(box);
  text.replace(right, box.size(), "<geometry><mesh filename=\"" + mesh + "\"/></geometry>");
  text.replace(text.rfind("<origin xyz=\"0.015 0 -0.064\"/>", right), 30, "<origin xyz=\"0 0 0\"/>");
  const RobotModel m = load_text("other_biped_feet.urdf", text);  // meshes not loaded: the layout reads the bounds
  const draco::Layout l = draco::resolve_layout(m, other_spec());
  for (int side : {draco::kLeft, draco::kRight}) {
    EXPECT_LT((l.feet[side].toe_m - Eigen::Vector3d(0.08, 0.0, -0.074)).norm(), 1e-6) << side;
    EXPECT_LT((l.feet[side].heel_m - Eigen::Vector3d(-0.05, 0.0, -0.074)).norm(), 1e-6) << side;
    EXPECT_TRUE(l.feet[side].link_from_sole.linear().isIdentity(1e-6)) << side;
  }
}

TEST(DracoLayout, ExplicitFeetNeedNoGeometry) {
  std::string text = test::other_biped_urdf(shipped_text(), source_path("assets/draco"));
  for (int i = 0; i < 2; ++i) {
    const size_t a = text.find("<collision>"), b = text.find("</collision>", a);
    text.erase(a, b + 12 - a);
  }
  const RobotModel m = load_text("other_biped_bare.urdf", text);
  draco::LayoutSpec s = other_spec();
  EXPECT_NE(expect_input_error([&] { draco::resolve_layout(m, s); }).find("left foot 'LeftSole' has no collision geometry"),
            std::string::npos);
  for (auto& f : s.feet) {
    f.toe_m = Eigen::Vector3d(0.1, 0.0, -0.07);
    f.heel_m = Eigen::Vector3d(-0.04, 0.0, -0.07);
    f.sole_normal = Eigen::Vector3d(0.0, 0.0, 2.0);
  }
  const draco::Layout l = draco::resolve_layout(m, s);
  EXPECT_LT((l.feet[draco::kRight].link_from_sole.translation() - Eigen::Vector3d(0.03, 0.0, -0.07)).norm(), 1e-15);
  EXPECT_TRUE(l.feet[draco::kRight].link_from_sole.linear().isIdentity(0.0));
}

TEST(DracoLayout, LayoutsThatDoNotFitNameWhatIsMissing) {
  const std::string base = test::other_biped_urdf(shipped_text(), source_path("assets/draco"));
  const RobotModel m = load_text("other_biped.urdf", base);
  struct Row {
    std::string name;
    std::function<void(draco::LayoutSpec&, std::string&)> edit;
    std::vector<std::string> fragments;
  };
  const Row rows[] = {
      {"shipped names", [](draco::LayoutSpec& s, std::string&) { s = draco::LayoutSpec{}; },
       {"torso link (robot.torso_link)", "no link 'torso'", "it has: Pelvis"}},
      {"a missing joint", [](draco::LayoutSpec& s, std::string&) { s.joints[draco::kRight][3] = "RKnee"; },
       {"right_knee role (robot.joints.right_knee)", "no joint 'RKnee'", "RightKnee"}},
      {"a prismatic knee",
       [](draco::LayoutSpec&, std::string& t) {
         const size_t k = t.find("<joint name=\"LeftKnee\"");
         t.replace(t.find("type=\"revolute\"", k), 15, "type=\"prismatic\"");
       },
       {"joint 'LeftKnee' is prismatic", "left_knee", "must be revolute"}},
      {"roles swapped",
       [](draco::LayoutSpec& s, std::string&) { std::swap(s.joints[draco::kLeft][0], s.joints[draco::kLeft][1]); },
       {"to the left foot 'LeftSole' are [LeftHipYaw, LeftHipRoll, LeftHipPitch, LeftKnee, LeftAnkle]",
        "not the left leg's hip_yaw, hip_roll, hip_pitch, knee, ankle [LeftHipRoll, LeftHipYaw"}},
      {"a four-joint leg (ankle welded)",
       [](draco::LayoutSpec&, std::string& t) {
         const size_t k = t.find("<joint name=\"RightAnkle\"");
         t.replace(t.find("type=\"revolute\"", k), 15, "type=\"fixed\"");
       },
       {"joint 'RightAnkle' is fixed", "right_ankle"}},
      {"an extra movable joint",
       [](draco::LayoutSpec&, std::string& t) {
         t.replace(t.rfind("</robot>"), 8,
                   "<link name=\"Antenna\"><inertial><mass value=\"0.1\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" "
                   "iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link><joint name=\"Slide\" type=\"prismatic\">"
                   "<parent link=\"Pelvis\"/><child link=\"Antenna\"/><axis xyz=\"0 0 1\"/>"
                   "<limit lower=\"0\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/></joint></robot>");
       },
       {"prismatic joint 'Slide' is in neither leg", "two legs of five revolute joints"}},
      {"the torso not the root",
       [](draco::LayoutSpec& s, std::string&) { s.torso = "LeftThigh"; },
       {"must be the root link", "'LeftThigh' hangs below 'Pelvis'"}},
      {"a foot off its leg",
       [](draco::LayoutSpec& s, std::string&) { s.feet[draco::kLeft].link = "RightSole"; },
       {"to the left foot 'RightSole' are [RightHipYaw"}},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.name);
    draco::LayoutSpec s = other_spec();
    std::string text = base;
    r.edit(s, text);
    const RobotModel edited = text == base ? m : load_text("other_biped_edit.urdf", text);
    const std::string msg = expect_input_error([&] { draco::resolve_layout(edited, s); });
    for (const auto& f : r.fragments) EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

TEST(DracoLayout, StanceOutsideTheJointLimitsIsAnInputError) {
  // Ankle limits [0.95, 2.44] (the published DRACO's are [0.901, 2.44]): the shipped stance needs 0.919 rad.
  std::string text = test::other_biped_urdf(shipped_text(), source_path("assets/draco"));
  for (size_t p = 0; (p = text.find("lower=\"0.07\" upper=\"1.61\"", p)) != std::string::npos;) {
    text.replace(p, 25, "lower=\"0.95\" upper=\"2.44\"");
  }
  const RobotModel m = load_text("other_biped_limits.urdf", text);
  const draco::Layout l = draco::resolve_layout(m, other_spec());
  const std::string msg = expect_input_error([&] { draco::nominal_joint_positions(m, 1.6, l); });
  for (const char* f : {"robot.knee_rad = 1.6", "joint 'LeftAnkle' (left_ankle)", "outside its limits [0.95, 2.44]"}) {
    EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
  // A smaller knee bend leans the thigh less and fits.
  EXPECT_NO_THROW(draco::nominal_joint_positions(m, 1.2, l));
}

// The stance by torso height: the knee bend of the shipped stance's torso height is the shipped knee, on
// the other biped too; a height out of reach names the reach.
TEST(DracoLayout, TorsoHeightGivesTheKneeBend) {
  const auto shipped = draco::load(source_path(draco::kUrdfPath), false);
  const double h = draco::standing_root_pose(*shipped, draco::nominal_joint_positions(*shipped)).translation().z();
  EXPECT_NEAR(draco::knee_for_torso_height(*shipped, h), draco::kNominalKnee_rad, 1e-9);
  const RobotModel m = load_text("other_biped.urdf", test::other_biped_urdf(shipped_text(), source_path("assets/draco")));
  const draco::Layout l = draco::resolve_layout(m, other_spec());
  EXPECT_NEAR(draco::knee_for_torso_height(m, h, l), draco::kNominalKnee_rad, 1e-9);
  const std::string msg = expect_input_error([&] { draco::knee_for_torso_height(m, 2.0, l); });
  EXPECT_NE(msg.find("robot.torso_height_m = 2 m is out of the stance's reach"), std::string::npos) << msg;
}

}  // namespace
}  // namespace phd::physics
