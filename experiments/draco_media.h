// SPDX-License-Identifier: BSD-3-Clause
// Video and snapshots of the DRACO experiments (phd_render, headless through OSMesa), as in Fig. 9:
// the cases stand side by side, each with its centre of mass as a ball and the sinusoidal push as an
// arrow along the vertical through the centre of mass.
//
// Experiment-file keys: the [render] keys of media.h (size, fps, antialiasing, shadows, preset, font,
// camera) with these DRACO defaults: rig_spacing_m = 1.0 (cases side by side along x),
// push_arrow_m_per_N = 0.006 (arrow length per newton of push), camera.link = "torso" (track mode).
// Frames are rendered at simulation time stamps k / fps from the recorded states (base pose and joint
// angles at the ticks frames show, and the last one, recorded only when a video or snapshot is asked
// for), so the video plays in real time. A case that fell is shown up to its fall and then held, its label saying so.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "experiments/draco_spec.h"
#include "experiments/experiment.h"
#include "experiments/media.h"
#include "physics/robot_model.h"
#include "render/scene.h"

namespace phd::exp {

// The simulated robot's state at the ticks frames show of one case (and at its last tick, where a case
// that fell is held): what a frame needs, bounded by the number of frames rather than the run's length.
struct DracoPoseTrace {
  double dt_s = 1e-3;
  std::int64_t steps = 0;                          // ticks simulated
  std::vector<std::int64_t> tick;                  // [recorded] which ticks (sorted)
  std::vector<Eigen::Isometry3d> world_from_base;  // [recorded]
  int n_dofs = 0;
  std::vector<double> q_rad;                       // [recorded * n_dofs] joint angles, RobotModel DoF order
  std::vector<Eigen::Vector3d> com_m;              // [recorded] centre of mass (world)
  std::vector<double> push_N;                      // [recorded] vertical push on the torso (+z up)
  // Before the run: the ticks to record (sorted, unique) and the DoF count.
  void start(const std::vector<std::int64_t>& wanted_ticks, int dofs);
  // Tick i's state: recorded when wanted, else held as the latest until the next one.
  void push(std::int64_t i, const Eigen::Isometry3d& base, const Eigen::VectorXd& q, const Eigen::Vector3d& com,
            double push);
  // After the run of `steps` ticks: adds the last tick if it was not recorded.
  void finish(std::int64_t steps_run);
  std::int64_t ticks() const { return steps; }
  // The recorded index of the tick shown at t_s: the nearest tick, the last one after the case ended.
  std::size_t index_at(double t_s) const;

 private:
  std::vector<std::int64_t> wanted_;
  std::size_t next_ = 0;
  std::int64_t last_tick_ = -1;
  Eigen::Isometry3d last_base_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd last_q_;
  Eigen::Vector3d last_com_ = Eigen::Vector3d::Zero();
  double last_push_ = 0.0;
  void record(std::int64_t i, const Eigen::Isometry3d& base, const Eigen::VectorXd& q, const Eigen::Vector3d& com,
              double push);
};

MediaDefaults draco_media_defaults();

// Fills `scene` with every case at simulation time t_s (the last recorded tick after a case ends).
// model: DRACO with its meshes (visuals are the same for every payload).
struct DracoSceneBuilder {
  DracoSceneBuilder(const MediaSpec& media, std::shared_ptr<const physics::RobotModel> model, std::size_t cases);
  void build(const std::vector<const DracoPoseTrace*>& traces, double t_s, render::Scene& scene);

  const MediaSpec& media;
  std::shared_ptr<const physics::RobotModel> model;
  std::vector<Eigen::Vector3d> rig_offsets_m;           // [cases] world offset of each case's robot
  std::vector<std::vector<Eigen::Isometry3d>> link_poses;  // [cases][links] of the last build
  render::Camera default_camera;                        // frames all cases from the side
  int track_link = -1;                                  // render.camera.link, resolved once (track mode)
  Eigen::VectorXd q_scratch;                            // [n] one tick's joint angles
};

// Case ci's colour in figures, the GUI and the video's labels: its controller's hue (by its laws),
// lighter per payload (render/palette.h); figures also draw payload cases dashed.
Eigen::Vector4d draco_case_rgba(const DracoSpec& spec, int ci);

// What the figures show of one case (filled by the DRACO runner).
struct DracoCurves {
  std::string label;
  Eigen::Vector4d rgba{0.0, 0.0, 0.0, 1.0};  // its colour (draco_case_rgba)
  bool dashed = false;                     // payload cases
  std::vector<double> t_s;                 // impulse response time from the impulse [s]
  std::vector<double> hip_rad, knee_rad;   // q - q_ref (the run without the impulse) [rad]
  std::vector<std::vector<double>> loop_dq_rad, loop_tau_Nm;  // [loop joint][samples] last push cycle
};

// figures/impulse.{png,svg} (Fig. 7: hip pitch and knee response of every case) when t_s is filled, and
// figures/loops.{png,svg} (Fig. 8: tau_LL over dq = q_des - q for each loop joint over the last push
// cycle) when loops are. Written when ctx.out and ctx.options.figures.
void write_draco_figures(RunContext& ctx, const MediaSpec& media, const std::string& hip_name,
                         const std::string& knee_name, const std::vector<std::string>& loop_names,
                         const std::vector<DracoCurves>& curves);

// After the simulation: video (ctx.options.video) and snapshot (ctx.options.snapshot_time_s, which must
// lie in [0, duration_s]). labels[i] names case i in the frames, in colour label_rgba[i].
// model: DRACO with its meshes (physics::draco::load(urdf, true)), read before the run.
void write_draco_media(RunContext& ctx, const MediaSpec& media, double duration_s,
                       std::shared_ptr<const physics::RobotModel> model,
                       const std::vector<std::string>& labels, const std::vector<Eigen::Vector4d>& label_rgba,
                       const std::vector<const DracoPoseTrace*>& traces);

}  // namespace phd::exp
