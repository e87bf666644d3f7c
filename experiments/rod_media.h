// Figures, video and snapshots of the rod experiments (phd_render, headless through OSMesa).
//
// Experiment-file keys (all optional), read before the unknown-key check:
//   [render]        width = 1280, height = 720 (video and snapshot size, px, even), fps = 30,
//                   antialiasing = "fxaa" | "msaa" | "none" (FXAA post-process on a 1-sample frame, or
//                   multisampling), msaa_samples = 4 (only with "msaa"; given alone it implies "msaa", 1 = none),
//                   shadows = true, video_preset = "veryfast" (x264 speed preset, ultrafast .. placebo),
//                   font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
//                   torque_arrow_m_per_Nm = 0.5 (arrow length of the chirp torque, drawn as the
//                   equivalent force at the tip), rig_spacing_m = 0.8 (cases stand side by side along x),
//                   figure_width = 1100, figure_height = 800 (px)
//   [render.camera] mode = "fixed" | "orbit" | "track", eye_m = [x, y, z], target_m = [x, y, z],
//                   fov_deg = 40, orbit_period_s = 20 (orbit), link = "tip" (track; target_m is then
//                   an offset from the link origin), case = 0 (track: which case's rig)
// Outputs (run directory): figures/bode.{png,svg} (Fig. 5), figures/loops.{png,svg} (Fig. 6 d-f),
// figures/timeseries.{png,svg}; video.mp4 with --video. Frames are rendered at simulation time stamps
// k / fps from q recorded at those ticks only (forward kinematics), so the video plays in real time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/rod_experiment.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"
#include "render/video_writer.h"

namespace phd::exp {

// The [render] keys are shared by the rod and DRACO experiments; what differs is given here.
struct MediaDefaults {
  std::string camera_link = "tip";                        // render.camera.link default (track mode)
  double rig_spacing_m = 0.8;                             // render.rig_spacing_m default
  std::string arrow_key = "render.torque_arrow_m_per_Nm"; // the disturbance arrow's scale key ...
  double arrow_scale = 0.5;                               // ... and its default
};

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

// Reads the [render] keys; fails (InputError naming the key) on bad values or a missing font file.
MediaSpec read_media_spec(Config& config, const MediaDefaults& defaults = {});

// Shared by the rod and DRACO media writers.
std::string media_progress_bar(double fraction);  // "[#####.....]"
// InputError "--time T: expected a time in [0, duration] s" unless 0 <= t_s <= duration_s.
void check_snapshot_time(double t_s, double duration_s);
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

// After the simulation: figures (when ctx.out and ctx.options.figures), video (ctx.options.video),
// snapshot (ctx.options.snapshot_time_s). Called once at the end of run_rod_experiment. drawn_models[i]:
// case i's model with its meshes (read before the run, only when a video or snapshot is drawn).
void write_rod_media(RunContext& ctx, const RodSpec& spec, const MediaSpec& media,
                     const std::vector<RodCaseResult>& results,
                     const std::vector<std::shared_ptr<const physics::RobotModel>>& drawn_models);

// The scene at sample index `tick` of every case: rigs side by side, centre-of-mass balls, torque arrows.
// models[i]: the rod model of case i. Exposed for tests and benchmarks.
struct RodSceneBuilder {
  RodSceneBuilder(const RodSpec& spec, const MediaSpec& media,
                  std::vector<std::shared_ptr<const physics::RobotModel>> models);
  // Fills `scene` (reusing its storage) for time t_s of the recorded frame states.
  void build(const std::vector<const RodMediaTrace*>& traces, double t_s, render::Scene& scene);

  const RodSpec& spec;
  const MediaSpec& media;
  std::vector<std::shared_ptr<const physics::RobotModel>> models;
  std::vector<Eigen::Isometry3d> rig_poses;      // world_from_root per case
  std::vector<std::vector<Eigen::Isometry3d>> link_poses;
  render::Camera default_camera;                 // frames all rigs
};

}  // namespace phd::exp
