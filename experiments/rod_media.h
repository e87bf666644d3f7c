// SPDX-License-Identifier: BSD-3-Clause
// Figures, video and snapshots of the rod experiments (phd_render, headless through OSMesa).
//
// Experiment-file keys: the [render] keys of experiments/media.h, with the rod defaults
// torque_arrow_m_per_Nm = 0.5 (arrow length of the chirp torque, drawn as the equivalent force at the tip),
// rig_spacing_m = 0.8 and camera.link = "tip".
// Outputs (run directory): figures/bode.{png,svg} (Fig. 5), figures/loops.{png,svg} (Fig. 6 d-f),
// figures/timeseries.{png,svg}; video.mp4 with --video. Frames are rendered at simulation time stamps
// k / fps from q recorded at those ticks only (forward kinematics), so the video plays in real time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/media.h"
#include "experiments/rod_experiment.h"
#include "experiments/rod_keys.h"
#include "render/scene.h"

namespace phd::exp {

// After the simulation: figures (when ctx.out and ctx.options.figures), video (ctx.options.video),
// snapshot (ctx.options.snapshot_time_s). Called once at the end of run_rod_experiment. drawn_models[i]:
// case i's model with its meshes (read before the run, only when a video or snapshot is drawn).
void write_rod_media(RunContext& ctx, const RodSpec& spec, const MediaSpec& media,
                     const std::vector<RodCaseResult>& results,
                     const std::vector<std::shared_ptr<const physics::RobotModel>>& drawn_models);

// Case i's colour in figures, video and the GUI: its controller's hue (file order), lighter per tip mass.
Eigen::Vector4d rod_case_rgba(const RodSpec& spec, std::size_t i);

// The scene at sample index `tick` of every case: rigs side by side, centre-of-mass balls, torque arrows.
// models[i]: the rod model of case i. Exposed for tests and benchmarks.
struct RodSceneBuilder {
  RodSceneBuilder(const RodSpec& spec, const MediaSpec& media,
                  std::vector<std::shared_ptr<const physics::RobotModel>> models);
  // Fills `scene` (reusing its storage) for time t_s of the recorded frame states.
  void build(const std::vector<const RodMediaTrace*>& traces, double t_s, render::Scene& scene);
  // Fills `scene` for time t_s with case i at joint angle q_rad[i] under excitation torque tau_ext_Nm[i]
  // (a live session's state).
  void build_state(const std::vector<double>& q_rad, const std::vector<double>& tau_ext_Nm, double t_s,
                   render::Scene& scene);

  const RodSpec& spec;
  const MediaSpec& media;
  std::vector<std::shared_ptr<const physics::RobotModel>> models;
  std::vector<Eigen::Isometry3d> rig_poses;      // world_from_root per case
  std::vector<std::vector<Eigen::Isometry3d>> link_poses;
  render::Camera default_camera;                 // frames all rigs

 private:
  void add_markers(size_t i, double tau_ext_Nm, render::Scene& scene) const;
  std::vector<double> q_scratch, tau_scratch;    // one build's states
};

}  // namespace phd::exp
