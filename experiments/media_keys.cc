// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/media_keys.h"

#include <iterator>

#include "render/font.h"
#include "render/video_writer.h"

namespace phd::exp {

std::vector<KeySpec> media_keys(const MediaDefaults& d) {
  using T = KeyType;
  const std::vector<std::string> presets(std::begin(render::VideoWriter::kH264Presets),
                                         std::end(render::VideoWriter::kH264Presets));
  return {
      {.key = "render.width", .type = T::kInteger, .def = std::int64_t{1280}, .min = 2, .max = 7680, .unit = "px",
       .description = "video and snapshot width", .range_note = "even (H.264)"},
      {.key = "render.height", .type = T::kInteger, .def = std::int64_t{720}, .min = 2, .max = 4320, .unit = "px",
       .description = "video and snapshot height", .range_note = "even (H.264)"},
      {.key = "render.fps", .type = T::kInteger, .def = std::int64_t{30}, .min = 1, .max = 240, .unit = "1/s",
       .description = "video frames per simulated second (frames at sim times k / fps)"},
      {.key = "render.antialiasing", .type = T::kChoice, .choices = {"fxaa", "msaa", "none"},
       .description = "FXAA post-process on a 1-sample frame, multisampling, or none",
       .default_note = "\"fxaa\"; \"msaa\" when only render.msaa_samples is given"},
      {.key = "render.msaa_samples", .type = T::kInteger, .def = std::int64_t{4}, .min = 1, .max = 16,
       .description = "samples per pixel of multisampling (1: none)", .range_note = "only with antialiasing = \"msaa\""},
      {.key = "render.shadows", .type = T::kBool, .def = true, .description = "shadow mapping in the 3D view"},
      {.key = "render.video_preset", .type = T::kChoice, .def = std::string("veryfast"), .choices = presets,
       .description = "x264 speed preset of video.mp4"},
      {.key = "render.font", .type = T::kString, .def = std::string(render::kDefaultFontPath),
       .description = "TrueType font of captions and figures", .range_note = "an existing font file"},
      {.key = d.arrow_key, .type = T::kNumber, .def = d.arrow_scale, .min = 0.0, .max = 100.0, .unit = d.arrow_unit,
       .description = "length of the disturbance arrow per unit of disturbance (0: no arrow)"},
      {.key = "render.rig_spacing_m", .type = T::kNumber, .def = d.rig_spacing_m, .min = 0.0, .max = 100.0, .unit = "m",
       .description = "distance between the cases' rigs, side by side along x"},
      {.key = "render.figure_width", .type = T::kInteger, .def = std::int64_t{1100}, .min = 320, .max = 4096,
       .unit = "px", .description = "figure width"},
      {.key = "render.figure_height", .type = T::kInteger, .def = std::int64_t{800}, .min = 240, .max = 4096,
       .unit = "px", .description = "figure height"},
      {.key = "render.camera.mode", .type = T::kChoice, .def = std::string("fixed"), .choices = {"fixed", "orbit", "track"},
       .description = "fixed view, orbit about the target, or follow render.camera.link"},
      // Within 1 km of the origin: the scenes are a few metres across, farther is a typo.
      {.key = "render.camera.eye_m", .type = T::kNumberTriple, .min = -1e3, .max = 1e3, .unit = "m",
       .description = "camera position (track mode: offset from the tracked link)",
       .default_note = "a view framing every rig"},
      {.key = "render.camera.target_m", .type = T::kNumberTriple, .min = -1e3, .max = 1e3, .unit = "m",
       .description = "point looked at (track mode: offset from the tracked link)",
       .default_note = "a view framing every rig"},
      {.key = "render.camera.fov_deg", .type = T::kNumber, .def = 40.0, .min = 5.0, .max = 150.0, .unit = "deg",
       .description = "vertical field of view"},
      {.key = "render.camera.orbit_period_s", .type = T::kNumber, .def = 20.0, .min = 1e-3, .max = 1e6, .unit = "s",
       .description = "time of one orbit", .range_note = "read with mode = \"orbit\""},
      {.key = "render.camera.link", .type = T::kString, .def = d.camera_link,
       .description = "link the camera follows", .range_note = "a link of the robot; read with mode = \"track\""},
      {.key = "render.camera.case", .type = T::kInteger, .def = std::int64_t{0}, .min = 0, .max = 1e6,
       .description = "index of the case whose rig the camera follows",
       .range_note = "< the number of cases; read with mode = \"track\""},
  };
}

}  // namespace phd::exp
