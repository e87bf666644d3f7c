// SPDX-License-Identifier: BSD-3-Clause
// Media code shared by the rod and DRACO experiments: the [render] settings (keys in
// experiments/media_keys.h), the snapshot and video loop over a scene builder, the camera, and the
// ticks whose states frames show.
//
// Experiment-file keys (all optional; `phdlab keys EXPERIMENT` lists them with their ranges):
//   [render]        width = 1280, height = 720 (video and snapshot size, px, even), fps = 30,
//                   antialiasing = "fxaa" | "msaa" | "none" (FXAA post-process on a 1-sample frame, or
//                   multisampling), msaa_samples = 4 (only with "msaa"; given alone it implies "msaa", 1 = none),
//                   shadows = true, video_preset = "veryfast" (x264 speed preset, ultrafast .. placebo),
//                   font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", the disturbance arrow's scale
//                   (rod: torque_arrow_m_per_Nm = 0.5; DRACO: push_arrow_m_per_N = 0.006), rig_spacing_m
//                   (cases stand side by side along x), figure_width = 1100, figure_height = 800 (px)
//   [render.camera] mode = "fixed" | "orbit" | "track", eye_m = [x, y, z], target_m = [x, y, z],
//                   fov_deg = 40, orbit_period_s = 20 (orbit), link (track; target_m is then an offset
//                   from the link origin), case = 0 (track: which case's rig)
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/media_keys.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"
#include "render/video_writer.h"

namespace phd::exp {

struct MediaSpec {
  render::VideoSettings video;              // [render] width, height, fps
  int msaa_samples = 1;                     // [render] antialiasing / msaa_samples
  bool fxaa = true;
  bool shadows = true;
  std::string font_path;
  double arrow_scale = 0.5;                 // disturbance arrow length: m per N m (rod torque), m per N (push)
  double rig_spacing_m = 0.8;
  int figure_width_px = 1100, figure_height_px = 800;
  render::CameraRig camera;                 // track_link resolved from camera_link when the model is known
  std::string camera_link = "tip";
  int camera_case = 0;
};

// Reads the [render] keys through `table` (which holds media_keys(defaults)); fails (InputError naming
// the key) on bad values or a missing font file.
MediaSpec read_media_spec(Config& config, const KeyTable& table, const MediaDefaults& defaults);
// As above through a table of the media keys alone (DRACO, until its own table includes them).
MediaSpec read_media_spec(Config& config, const MediaDefaults& defaults = {});

std::string media_progress_bar(double fraction);  // "[#####.....]"
// InputError "--time T: expected a time in [0, duration] s" unless 0 <= t_s <= duration_s.
void check_snapshot_time(double t_s, double duration_s);
// The ticks frames show, sorted and unique: the snapshot's (ctx.options.snapshot_time_s) and, when
// ctx.out and ctx.options.video, every video frame's (k / fps over [0, duration_s]); t / dt rounded,
// clamped to [0, max_tick].
std::vector<std::int64_t> media_frame_ticks(const MediaSpec& media, const RunContext& ctx, double dt_s,
                                            double duration_s, std::int64_t max_tick);
// The snapshot (ctx.options.snapshot_time_s, to snapshot_path) and, when ctx.out and ctx.options.video,
// DIR/video.mp4 of frames at sim times k / fps over [0, duration_s]: build(t, scene) fills the scene,
// overlay(t, scene, frame) draws captions on the rendered frame.
void render_media(RunContext& ctx, const MediaSpec& media, double duration_s, render::GlContext& gl,
                  const std::function<void(double, render::Scene&)>& build,
                  const std::function<void(double, const render::Scene&, render::Image&)>& overlay);
// The camera of a scene at t_s: media.camera, with the eye and target the file leaves out taken from
// default_camera, or in track mode from the offsets given (relative to link `track_link` of the tracked
// rig, whose link poses are given).
render::Camera media_camera(const MediaSpec& media, const render::Camera& default_camera, double t_s, int track_link,
                            const std::vector<Eigen::Isometry3d>& tracked_link_poses,
                            const Eigen::Vector3d& track_eye_offset_m, const Eigen::Vector3d& track_target_offset_m);

}  // namespace phd::exp
