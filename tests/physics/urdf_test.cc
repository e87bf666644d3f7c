// URDF loading: structure, overrides, and one clear error per kind of bad input.
#include <gtest/gtest.h>

#include "physics/errors.h"
#include "physics/robot_model.h"
#include "test_util.h"

namespace phd::physics {
namespace {

using test::source_path;
using test::test_data;
using test::write_temp;

TEST(Urdf, LoadsTheRodRig) {
  const RobotModel m = load_urdf(source_path("assets/rod/rod.urdf"));
  EXPECT_EQ(m.name, "rod_rig");
  ASSERT_EQ(m.links.size(), 3u);
  EXPECT_EQ(m.links[0].name, "mount");
  EXPECT_EQ(m.num_dofs, 1);
  EXPECT_EQ(m.joints[m.dof_joints[0]].name, "rod_joint");
  EXPECT_EQ(m.joints[1].type, JointType::Fixed);
  // Meshes come through assimp: an OBJ for the mount, an STL for the tip weight.
  ASSERT_EQ(m.links[0].visuals.size(), 1u);
  ASSERT_TRUE(m.links[0].visuals[0].geometry.mesh);
  EXPECT_GT(m.links[0].visuals[0].geometry.mesh->parts.front().indices.size(), 30u);
  ASSERT_TRUE(m.links[2].visuals[0].geometry.mesh);
  EXPECT_NEAR(m.links[2].visuals[0].geometry.mesh->bounds.max().y(), 0.03, 1e-6);
  EXPECT_TRUE(m.links[1].visuals[0].has_color);
}

TEST(Urdf, MassOverrideScalesInertia) {
  UrdfLoadOptions opt;
  opt.link_mass_kg["tip"] = 4.56;
  const RobotModel m = load_urdf(source_path("assets/rod/rod.urdf"), opt);
  const int tip = m.link_index("tip");
  EXPECT_DOUBLE_EQ(m.links[tip].inertial.mass_kg, 4.56);
  EXPECT_NEAR(m.links[tip].inertial.inertia_kgm2(1, 1), 5.28e-4 * 4.56 / 0.66, 1e-12);
}

TEST(Urdf, DepthFirstOrderAndAllJointTypes) {
  const RobotModel m = load_urdf(test_data("physics/data/chain3.urdf"));
  ASSERT_EQ(m.links.size(), 5u);
  EXPECT_EQ(m.num_dofs, 3);
  for (size_t j = 0; j < m.joints.size(); ++j) EXPECT_EQ(m.joints[j].child_link, static_cast<int>(j) + 1);
  EXPECT_EQ(m.joints[m.joint_index("p2")].type, JointType::Prismatic);
  EXPECT_EQ(m.joints[m.joint_index("c3")].type, JointType::Continuous);
  EXPECT_NEAR(m.joints[0].axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(m.total_mass_kg(), 4.9, 1e-12);
  EXPECT_THROW(m.require_link("nope", "test"), InputError);
}

// Every bad input gives an InputError whose one-line message names the file and the element.
void expect_input_error(const std::string& path, const std::vector<std::string>& must_contain,
                        const UrdfLoadOptions& opt = {}) {
  try {
    load_urdf(path, opt);
    FAIL() << "expected InputError for " << path;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    for (const auto& s : must_contain) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
  }
}

const char* kLink = R"(<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)";

TEST(Urdf, BadInputs) {
  expect_input_error("/nonexistent/robot.urdf", {"cannot open"});
  expect_input_error(write_temp("malformed.urdf", "<robot name='x'><link name='a'>"), {"malformed URDF"});
  expect_input_error(write_temp("negmass.urdf", R"(<robot name="x"><link name="a"><inertial><mass value="-1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>)"),
                     {"link 'a'", "mass"});
  expect_input_error(write_temp("badinertia.urdf", R"(<robot name="x"><link name="a"><inertial><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="5"/></inertial></link></robot>)"),
                     {"link 'a'", "triangle inequality"});
  expect_input_error(write_temp("nomesh.urdf", std::string(R"(<robot name="x">)") + kLink +
                                                   R"(<link name="b"><visual><geometry><mesh filename="missing.stl"/></geometry></visual></link>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)"),
                     {"link 'b'", "missing.stl", "not found"});
  const std::string garbage = test_data("physics/data/garbage.xyz");
  expect_input_error(write_temp("badmesh.urdf", std::string(R"(<robot name="x">)") + kLink +
                                                    R"(<link name="b"><visual><geometry><mesh filename=")" + garbage +
                                                    R"("/></geometry></visual></link>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)"),
                     {"link 'b'", "cannot read mesh"});
  expect_input_error(write_temp("floating.urdf", std::string(R"(<robot name="x">)") + kLink +
                                                     R"(<link name="b"/><joint name="j" type="planar"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>)"),
                     {"joint 'j'", "unsupported joint type"});
  expect_input_error(write_temp("massless.urdf", std::string(R"(<robot name="x">)") + kLink +
                                                     R"(<link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)"),
                     {"link 'b'", "no mass"});
  UrdfLoadOptions opt;
  opt.link_mass_kg["nosuch"] = 1.0;
  expect_input_error(source_path("assets/rod/rod.urdf"), {"nosuch"}, opt);
  opt.link_mass_kg = {{"tip", -2.0}};
  expect_input_error(source_path("assets/rod/rod.urdf"), {"tip", ">= 0"}, opt);
}

// Found by tests/fuzz/urdf_loader_fuzz: urdfdom parses joint graphs that are not trees. A joint from a
// link to itself dropped the link and its subtree without a word (and leaked the parsed model); a link
// with two parent joints was loaded twice, and a loop through the root's subtree recursed without end.
TEST(Urdf, JointsThatDoNotMakeATreeAreRefused) {
  const std::string tip = R"(<link name="c"><inertial><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)";
  const std::string hinge = R"(type="revolute"><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>)";
  auto joint = [&](const std::string& name, const std::string& parent, const std::string& child) {
    return "<joint name=\"" + name + "\" " + hinge + "<parent link=\"" + parent + "\"/><child link=\"" + child +
           "\"/></joint>";
  };
  const std::string head = std::string(R"(<robot name="x">)") + kLink + tip;
  expect_input_error(write_temp("selfloop.urdf", head + joint("j", "a", "b") + joint("k", "c", "c") +
                                                     R"(<link name="b"><inertial><mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>)"),
                     {"link 'c'", "not connected to the root link 'a'", "loop"});
  expect_input_error(write_temp("twoparents.urdf", head + R"(<link name="b"/>)" + joint("j", "a", "b") +
                                                       joint("k", "a", "c") + joint("l", "b", "c") + "</robot>"),
                     {"link 'c'", "child of two joints", "'k'", "'l'", "tree"});
  expect_input_error(write_temp("rootloop.urdf", head + R"(<link name="b"/>)" + joint("j", "a", "b") +
                                                     joint("k", "b", "c") + joint("l", "c", "b") + "</robot>"),
                     {"link 'b'", "child of two joints", "tree"});
}

// Found by tests/fuzz/urdf_loader_fuzz: TinyXML (under urdfdom) read past the end of a text that ends in
// a cut-short UTF-8 sequence (a heap over-read under AddressSanitizer); a NUL ended the file silently.
TEST(Urdf, TextThatIsNotUtf8IsRefused) {
  const std::string robot = std::string(R"(<robot name="x">)") + kLink + "</robot>\n";
  EXPECT_NO_THROW(load_urdf(write_temp("utf8.urdf", "<!-- caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82 -->\n" + robot)));
  expect_input_error(write_temp("cut.urdf", robot + "\xe0"), {"cut.urdf:2:", "byte", "not UTF-8"});
  expect_input_error(write_temp("latin1.urdf", "<!-- caf\xe9 -->\n" + robot), {"latin1.urdf:1:", "byte 9", "not UTF-8"});
  expect_input_error(write_temp("nul.urdf", robot + std::string(1, '\0') + "<robot name=\"y\"/>"),
                     {"nul.urdf:2:", "NUL"});
}

}  // namespace
}  // namespace phd::physics
