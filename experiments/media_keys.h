// SPDX-License-Identifier: BSD-3-Clause
// The [render] keys, shared by the rod and DRACO experiments (video, snapshot and figure settings,
// camera). The kinds differ only in a few defaults, given by MediaDefaults; media_keys() declares the
// entries of a kind's key table with them, and read_media_spec (experiments/media.h) reads through them.
#pragma once

#include <string>
#include <vector>

#include "experiments/key_table.h"

namespace phd::exp {

// What the [render] keys of one kind default to.
struct MediaDefaults {
  std::string camera_link = "tip";                        // render.camera.link default (track mode)
  double rig_spacing_m = 0.8;                             // render.rig_spacing_m default
  std::string arrow_key = "render.torque_arrow_m_per_Nm"; // the disturbance arrow's scale key ...
  double arrow_scale = 0.5;                               // ... and its default
  std::string arrow_unit = "m/(N m)";                     // ... and its unit
};

// The render.* entries of a key table for a kind with these defaults.
std::vector<KeySpec> media_keys(const MediaDefaults& defaults);

}  // namespace phd::exp
