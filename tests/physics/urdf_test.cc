// URDF loading: structure, overrides, and one clear error per kind of bad input.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "physics/input_file.h"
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


// A one-joint rig: fixed base, revolute joint, link 'rod' with the given <inertial> (or any other body).
std::string rig(const std::string& rod_body, const std::string& joint_extra = "") {
  return std::string(R"(<robot name="x"><link name="base"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/>)") + joint_extra + R"(</joint>
    <link name="rod">)" + rod_body + R"(</link></robot>)";
}
std::string inertial(const std::string& mass, const std::string& origin = "0.25 0 0", const std::string& ixx = "1e-3",
                     const std::string& iyy = "1e-3") {
  return R"(<inertial><origin xyz=")" + origin + R"("/><mass value=")" + mass + R"("/><inertia ixx=")" + ixx +
         R"(" ixy="0" ixz="0" iyy=")" + iyy + R"(" iyz="0" izz="1e-3"/></inertial>)";
}

// urdfdom drops these inertials silently (the link then has no mass, or a wrong one): they are refused.
TEST(Urdf, MalformedNumbersAreRefusedNotDropped) {
  struct Row {
    const char* name;
    std::string body, joint_extra;
    std::vector<std::string> words;
  };
  const Row rows[] = {
      {"mass_abc", inertial("abc"), "", {"link 'rod'", "<inertial><mass value>", "got \"abc\""}},
      {"mass_nan", inertial("nan"), "", {"link 'rod'", "<inertial><mass value>", "finite"}},
      {"mass_trailing", inertial("0.3kg"), "", {"link 'rod'", "<inertial><mass value>"}},
      {"mass_negative", inertial("-0.3"), "", {"link 'rod'", "<inertial><mass value>", ">= 0"}},
      {"origin_nan", inertial("0.3", "nan 0 0"), "", {"link 'rod'", "<inertial><origin xyz>", "3 finite numbers"}},
      {"origin_short", inertial("0.3", "0.25 0"), "", {"link 'rod'", "<inertial><origin xyz>"}},
      {"inertia_negative", inertial("0.3", "0 0 0", "-1e-3"), "", {"link 'rod'", "<inertial><inertia ixx>", ">= 0"}},
      {"inertia_inf", inertial("0.3", "0 0 0", "1e-3", "inf"), "", {"link 'rod'", "<inertial><inertia iyy>"}},
      {"inertia_missing", R"(<inertial><mass value="1"/></inertial>)", "", {"link 'rod'", "<inertia"}},
      {"two_inertials", inertial("1") + inertial("1"), "", {"link 'rod'", "more than one <inertial>"}},
      {"box_size", inertial("1") + R"(<visual><geometry><box size="0.1 0.1"/></geometry></visual>)", "",
       {"link 'rod'", "<visual><geometry><box size>"}},
      {"cylinder_zero", inertial("1") + R"(<collision><geometry><cylinder radius="0" length="1"/></geometry></collision>)", "",
       {"link 'rod'", "<collision><geometry><cylinder radius>", "> 0"}},
      {"rgba_range", inertial("1") + R"(<visual><geometry><sphere radius="0.1"/></geometry><material name="m"><color rgba="2 0 0 1"/></material></visual>)",
       "", {"link 'rod'", "<visual><material><color rgba>", "[0, 1]"}},
      {"axis_nan", inertial("1"), "", {"joint 'j'", "<axis xyz>"}},  // joint_extra below
      {"limit_effort", inertial("1"), "", {"joint 'j'", "<limit effort>"}},
      {"dynamics_nan", inertial("1"), R"(<dynamics damping="nan"/>)", {"joint 'j'", "<dynamics damping>"}},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.name);
    std::string text = rig(r.body, r.joint_extra);
    if (std::string(r.name) == "axis_nan") text.replace(text.find("0 1 0"), 5, "0 nan 0");
    if (std::string(r.name) == "limit_effort") text.replace(text.find("effort=\"1\""), 10, "effort=\"x\"");
    expect_input_error(write_temp(std::string(r.name) + ".urdf", text), r.words);
  }
  // Valid spellings still load: exponents, a leading '+', extra spaces between numbers.
  const RobotModel m = load_urdf(write_temp("ok.urdf", rig(inertial("3E-1", " +0.25  0 0 "))));
  EXPECT_DOUBLE_EQ(m.links[1].inertial.mass_kg, 0.3);
}

TEST(Urdf, OnlyRegularFilesOfBoundedSizeAreRead) {
  const std::filesystem::path dir = std::filesystem::path(write_temp("probe", "")).parent_path();
  const std::string fifo = (dir / "fifo.urdf").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_input_error(fifo, {"URDF file is not a regular file", "FIFO"});  // at once: never opened
  expect_input_error("/dev/zero", {"not a regular file", "character device"});
  expect_input_error(dir.string(), {"not a regular file", "folder"});
  const std::string big = (dir / "big.urdf").string();
  std::ofstream(big).put('<');
  std::filesystem::resize_file(big, kMaxUrdfFileBytes + 1);
  expect_input_error(big, {"more than the 16 MiB accepted"});
  // Meshes: the same, named through the link that uses them (with or without loading them).
  const std::string mesh_fifo = (dir / "m.stl").string();
  ASSERT_EQ(::mkfifo(mesh_fifo.c_str(), 0600), 0);
  for (const std::string& mesh : {mesh_fifo, std::string("/dev/zero")}) {
    const std::string urdf = write_temp("meshfifo.urdf", rig(inertial("1") + R"(<visual><geometry><mesh filename=")" +
                                                           mesh + R"("/></geometry></visual>)"));
    for (bool load : {false, true}) {
      UrdfLoadOptions opt;
      opt.load_meshes = load;
      expect_input_error(urdf, {"link 'rod'", mesh, "mesh file is not a regular file"}, opt);
    }
  }
  EXPECT_THROW(load_mesh(mesh_fifo), InputError);
}

// The shipped DRACO with one joint changed: refused as input, naming the joint.
TEST(Urdf, DracoWithAPrismaticLegJointIsAnInputError) {
  std::ifstream f(source_path("assets/draco/draco.urdf"));
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (size_t p = 0; (p = text.find("filename=\"meshes/", p)) != std::string::npos; ++p) {
    text.replace(p, 17, "filename=\"" + source_path("assets/draco/meshes/"));
  }
  const size_t knee = text.find("<joint name=\"l_knee\"");
  ASSERT_NE(knee, std::string::npos);
  text.replace(text.find("type=\"revolute\"", knee), 15, "type=\"prismatic\"");
  const std::string path = write_temp("draco_prismatic.urdf", text);
  try {
    draco::load(path, false);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ": joint 'l_knee' is prismatic"), std::string::npos) << msg;
  }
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
