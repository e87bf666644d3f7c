// SPDX-License-Identifier: BSD-3-Clause
// A biped that is not the shipped one, generated from the shipped URDF's text for the layout tests (issue
// 15 §2): every joint and link renamed (LeftHipYaw ..., Pelvis, LeftSole), each ankle joint frame pitched
// by -1.57 rad as in DRACO's published URDF (limits shifted by +1.57 rad, so the foot link frame at
// q + 1.57 is the shipped one at q and the foot's contents stay as they are), and the two collision
// spheres of each foot replaced by one box whose bottom edge runs from the shipped heel to the shipped toe
// (x from -0.05 to 0.08 m, bottom at z = -0.074 m): physically the shipped robot, in other words.
#pragma once

#include <map>
#include <stdexcept>
#include <string>

namespace phd::test {

struct OtherBipedOptions {
  bool pitched_ankles = true;
  bool box_feet = true;
};

// Joint and link names of the other biped, by shipped name.
inline const std::map<std::string, std::string>& other_biped_names() {
  static const std::map<std::string, std::string> names{
      {"torso", "Pelvis"},
      {"l_hip_yaw", "LeftHipYaw"}, {"l_hip_roll", "LeftHipRoll"}, {"l_hip_pitch", "LeftHipPitch"},
      {"l_knee", "LeftKnee"}, {"l_ankle", "LeftAnkle"},
      {"r_hip_yaw", "RightHipYaw"}, {"r_hip_roll", "RightHipRoll"}, {"r_hip_pitch", "RightHipPitch"},
      {"r_knee", "RightKnee"}, {"r_ankle", "RightAnkle"},
      {"l_hip_yaw_link", "LeftHipYawBody"}, {"l_hip_roll_link", "LeftHipRollBody"}, {"l_thigh", "LeftThigh"},
      {"l_shank", "LeftShin"}, {"l_foot", "LeftSole"},
      {"r_hip_yaw_link", "RightHipYawBody"}, {"r_hip_roll_link", "RightHipRollBody"}, {"r_thigh", "RightThigh"},
      {"r_shank", "RightShin"}, {"r_foot", "RightSole"}};
  return names;
}

inline void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
}

// shipped: the text of assets/draco/draco.urdf; mesh_dir: the folder its meshes/ are in (absolute).
inline std::string other_biped_urdf(std::string text, const std::string& mesh_dir, const OtherBipedOptions& o = {}) {
  replace_all(text, "filename=\"meshes/", "filename=\"" + mesh_dir + "/meshes/");
  for (const auto& [from, to] : other_biped_names()) {
    replace_all(text, "name=\"" + from + "\"", "name=\"" + to + "\"");
    replace_all(text, "link=\"" + from + "\"", "link=\"" + to + "\"");
  }
  for (const char* ankle : {"LeftAnkle", "RightAnkle"}) {
    const size_t at = text.find("<joint name=\"" + std::string(ankle) + "\"");
    const size_t end = text.find("</joint>", at);
    if (at == std::string::npos || end == std::string::npos) throw std::runtime_error("other_biped_urdf: no ankle");
    std::string joint = text.substr(at, end - at);
    if (o.pitched_ankles) {
      replace_all(joint, "rpy=\"0 0 0\"", "rpy=\"0 -1.57 0\"");
      replace_all(joint, "lower=\"-1.5\" upper=\"0.04\"", "lower=\"0.07\" upper=\"1.61\"");
    }
    text.replace(at, end - at, joint);
  }
  if (o.box_feet) {
    for (const char* foot : {"LeftSole", "RightSole"}) {
      const size_t at = text.find("<link name=\"" + std::string(foot) + "\"");
      const size_t first = text.find("<collision>", at);
      const size_t last = text.find("</link>", at);
      if (at == std::string::npos || first == std::string::npos || first > last) {
        throw std::runtime_error("other_biped_urdf: no foot collisions");
      }
      text.replace(first, last - first,
                   "<collision>\n      <origin xyz=\"0.015 0 -0.064\"/>\n"
                   "      <geometry><box size=\"0.13 0.04 0.02\"/></geometry>\n    </collision>\n  ");
    }
  }
  return text;
}

// The [robot] tables of an experiment file for the other biped (feet from their collision boxes).
inline std::string other_biped_robot_tables() {
  std::string s = "[robot.joints]\n";
  for (const char* side : {"left", "right"}) {
    const std::string prefix = std::string(side) == "left" ? "Left" : "Right";
    for (const auto& [role, name] : std::map<std::string, std::string>{{"hip_yaw", "HipYaw"},
                                                                        {"hip_roll", "HipRoll"},
                                                                        {"hip_pitch", "HipPitch"},
                                                                        {"knee", "Knee"},
                                                                        {"ankle", "Ankle"}}) {
      s += std::string(side) + "_" + role + " = \"" + prefix + name + "\"\n";
    }
  }
  s += "[robot.left_foot]\nlink = \"LeftSole\"\n[robot.right_foot]\nlink = \"RightSole\"\n";
  return s;
}

}  // namespace phd::test
