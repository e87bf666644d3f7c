// SPDX-License-Identifier: BSD-3-Clause
// Files of the other biped (tests/physics/other_biped.h) for runs of the real phdlab: other.urdf and
// other.toml (draco_stand.toml with its [robot] tables for the other names, feet from their collision boxes).
#pragma once

#include <string>

#include "tests/app/cli_harness.h"
#include "tests/physics/other_biped.h"

namespace phd::test {

// urdf_text: the other biped's URDF (default: other_biped_urdf of the shipped one).
inline void write_other_biped(const fs::path& d, std::string urdf_text = "") {
  if (urdf_text.empty()) urdf_text = other_biped_urdf(read_file(shipped("assets/draco/draco.urdf")), shipped("assets/draco"));
  write_file(d / "other.urdf", urdf_text);
  std::string toml = read_file(shipped("experiments/draco_stand.toml"));
  const size_t a = toml.find("[robot]"), b = toml.find("[wbc]");
  toml.replace(a, b - a,
               "[robot]\nurdf = \"other.urdf\"\ntorso_link = \"Pelvis\"\nknee_rad = 1.6\n" + other_biped_robot_tables() +
                   "\n");
  write_file(d / "other.toml", toml);
}

// The other biped's URDF with one edit of its text (find -> replace, first occurrence after `after`).
inline std::string edited_other_biped(const std::string& after, const std::string& find, const std::string& replace) {
  std::string t = other_biped_urdf(read_file(shipped("assets/draco/draco.urdf")), shipped("assets/draco"));
  const size_t p = t.find(find, after.empty() ? 0 : t.find(after));
  if (p == std::string::npos) throw std::runtime_error("edited_other_biped: no '" + find + "'");
  t.replace(p, find.size(), replace);
  return t;
}

}  // namespace phd::test
