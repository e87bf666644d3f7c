// SPDX-License-Identifier: BSD-3-Clause
// Small robot descriptions and meshes written by the tests themselves (issue 15, "bring your own robot"):
// a 6-joint arm with a mimic finger pair and a placeholder-inertia `world` root, axis-aligned boxes as
// Collada (Z-up or Y-up, any <unit meter>) and ASCII STL (with true or all-zero facet normals).
#pragma once

#include <Eigen/Geometry>  // cross products
#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace phd::test::byo {

// The 12 outward (counter-clockwise seen from outside) triangles of the box [lo, hi], as corner indices
// into corners(): bit 0 of an index is x (0: lo, 1: hi), bit 1 is y, bit 2 is z.
inline const std::array<std::array<int, 3>, 12>& box_triangles() {
  static const std::array<std::array<int, 3>, 12> t{{{0, 2, 3}, {0, 3, 1},    // z = lo (normal -z)
                                                     {4, 5, 7}, {4, 7, 6},    // z = hi
                                                     {0, 1, 5}, {0, 5, 4},    // y = lo
                                                     {2, 6, 7}, {2, 7, 3},    // y = hi
                                                     {0, 4, 6}, {0, 6, 2},    // x = lo
                                                     {1, 3, 7}, {1, 7, 5}}};  // x = hi
  return t;
}

inline std::vector<Eigen::Vector3d> corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < 8; ++i) c.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  return c;
}

inline std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// The box [lo, hi] (metres, in the z-up world of a URDF) as a Collada file whose <up_axis> is `up`
// ("Z_UP" or "Y_UP") and whose coordinates are in units of `meter` metres. A Y-up file stores world
// (x, y, z) as (x, z, -y): its +y is up.
inline std::string collada_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& up,
                               double meter, const std::string& rgb = "0.2 0.5 0.9") {
  std::string pos;
  for (const Eigen::Vector3d& w : corners(lo, hi)) {
    const Eigen::Vector3d f = (up == "Y_UP" ? Eigen::Vector3d(w.x(), w.z(), -w.y()) : w) / meter;
    pos += num(f.x()) + " " + num(f.y()) + " " + num(f.z()) + " ";
  }
  std::string p;
  for (const auto& tri : box_triangles()) p += std::to_string(tri[0]) + " " + std::to_string(tri[1]) + " " + std::to_string(tri[2]) + " ";
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter=")" + num(meter) + R"("/><up_axis>)" + up + R"(</up_axis></asset>
  <library_effects><effect id="fx"><profile_COMMON><technique sid="common"><lambert>
    <diffuse><color>)" + rgb + R"( 1</color></diffuse></lambert></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="mat" name="mat"><instance_effect url="#fx"/></material></library_materials>
  <library_geometries><geometry id="box" name="box"><mesh>
    <source id="box-pos"><float_array id="box-pos-array" count="24">)" + pos + R"(</float_array>
      <technique_common><accessor source="#box-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
    <triangles material="mat" count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>)" + p + R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n">
    <instance_geometry url="#box"><bind_material><technique_common>
      <instance_material symbol="mat" target="#mat"/></technique_common></bind_material></instance_geometry>
  </node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

// The box [lo, hi] as an ASCII STL; zero_normals: every facet normal "0 0 0", as some CAD exporters write.
inline std::string stl_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool zero_normals) {
  const std::vector<Eigen::Vector3d> c = corners(lo, hi);
  std::string s = "solid box\n";
  for (const auto& tri : box_triangles()) {
    const Eigen::Vector3d n = zero_normals ? Eigen::Vector3d::Zero()
                                           : Eigen::Vector3d((c[tri[1]] - c[tri[0]]).cross(c[tri[2]] - c[tri[0]]).normalized());
    s += " facet normal " + num(n.x()) + " " + num(n.y()) + " " + num(n.z()) + "\n  outer loop\n";
    for (int k : tri) s += "   vertex " + num(c[k].x()) + " " + num(c[k].y()) + " " + num(c[k].z()) + "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid box\n";
}

// <inertial> of a solid box of mass m [kg] and size (a, b, c) [m] centred at xyz.
inline std::string box_inertial(double m, double a, double b, double c, const std::string& xyz) {
  return "<inertial><origin xyz=\"" + xyz + "\"/><mass value=\"" + num(m) + "\"/><inertia ixx=\"" +
         num(m * (b * b + c * c) / 12) + "\" iyy=\"" + num(m * (a * a + c * c) / 12) + "\" izz=\"" +
         num(m * (a * a + b * b) / 12) + "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
}

// A 6-joint arm on a `world` root that carries a placeholder inertia (never simulated: welded to the
// fixed base), links of 0.2 m boxes along z, and a hand with two prismatic fingers, the second a <mimic>
// of the first. j3's limits [-2.5, -0.1] exclude 0, like a Panda's joint 4. `hand_visual` is put in the
// hand link (e.g. a mesh), `extra` before </robot>.
inline std::string arm6_urdf(const std::string& hand_visual = "", const std::string& extra = "") {
  std::string s = R"(<?xml version="1.0"?>
<robot name="arm6">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <link name="world"><inertial><mass value="0.001"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="1e-4" ixz="1e-4" iyz="1e-4"/></inertial></link>
  <joint name="world_to_base" type="fixed"><parent link="world"/><child link="base"/></joint>
  <link name="base"><inertial><mass value="2"/>
    <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="1e-4" ixz="1e-4" iyz="1e-4"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="grey"/></visual></link>
)";
  const char* axes[6] = {"0 0 1", "0 1 0", "0 1 0", "1 0 0", "0 1 0", "0 0 1"};
  const char* limits[6] = {R"(lower="-3" upper="3")", R"(lower="-2" upper="2")", R"(lower="-2.5" upper="-0.1")", "",
                           R"(lower="-2" upper="2")", R"(lower="-3" upper="3")"};
  std::string parent = "base";
  for (int i = 1; i <= 6; ++i) {
    std::string link = "l", joint = "j";  // l<i>, j<i>, built by += (see below)
    link += std::to_string(i);
    joint += std::to_string(i);
    const bool continuous = std::string(limits[i - 1]).empty();
    // Appended piece by piece: GCC 12 warns, wrongly, about "literal" + std::string&& here (-Wrestrict).
    for (const std::string& piece :
         {std::string("  <joint name=\""), joint, std::string("\" type=\""), std::string(continuous ? "continuous" : "revolute"),
          std::string("\"><parent link=\""), parent, std::string("\"/><child link=\""), link,
          std::string("\"/><origin xyz=\"0 0 "), std::string(i == 1 ? "0.1" : "0.2"), std::string("\"/><axis xyz=\""),
          std::string(axes[i - 1]), std::string("\"/><limit "), std::string(limits[i - 1]),
          std::string(" effort=\"50\" velocity=\"3\"/></joint>\n  <link name=\""), link, std::string("\">"),
          box_inertial(1.0 - 0.1 * i, 0.05, 0.05, 0.2, "0 0 0.1"),
          std::string("<visual><origin xyz=\"0 0 0.1\"/><geometry><box size=\"0.05 0.05 0.2\"/></geometry></visual></link>\n")}) {
      s += piece;
    }
    parent = link;
  }
  s += R"(  <joint name="hand_joint" type="fixed"><parent link="l6"/><child link="hand"/><origin xyz="0 0 0.2"/></joint>
  <link name="hand">)" + box_inertial(0.3, 0.08, 0.12, 0.04, "0 0 0.02") + hand_visual + R"(</link>
  <joint name="finger_joint1" type="prismatic"><parent link="hand"/><child link="finger1"/><origin xyz="0 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="finger1">)" + box_inertial(0.02, 0.02, 0.01, 0.05, "0 0.01 0.025") + R"(</link>
  <joint name="finger_joint2" type="prismatic"><parent link="hand"/><child link="finger2"/><origin xyz="0 0 0.04"/>
    <axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="finger_joint1"/></joint>
  <link name="finger2">)" + box_inertial(0.02, 0.02, 0.01, 0.05, "0 -0.01 0.025") + R"(</link>
)" + extra + "</robot>\n";
  return s;
}

}  // namespace phd::test::byo
