// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/draco_media.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "experiments/figure_files.h"
#include "experiments/output.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"
#include "physics/kinematics.h"
#include "render/font.h"
#include "render/gl_context.h"
#include "render/image.h"
#include "render/palette.h"
#include "render/scene_renderer.h"
#include "render/text_overlay.h"
#include "render/video_writer.h"

namespace phd::exp {
namespace {

// The hue of each controller of the file (render/palette.h), by its laws: mass-dependent damping green,
// PHD in either layer blue, PD red.
std::vector<std::size_t> draco_hues(const DracoSpec& spec) {
  std::vector<render::LawHue> laws;
  for (const DracoController& k : spec.controllers) {
    laws.push_back(k.low_level == LowLevelLaw::kMassDependent                                    ? render::LawHue::kMassDependent
                   : k.low_level == LowLevelLaw::kPhd || k.acceleration == AccelerationLaw::kPhd ? render::LawHue::kPhd
                                                                                                   : render::LawHue::kPd);
  }
  return render::controller_hues(laws);
}


}  // namespace

void DracoPoseTrace::start(const std::vector<std::int64_t>& wanted_ticks, int dofs) {
  n_dofs = dofs;
  wanted_ = wanted_ticks;
  next_ = 0;
  const std::size_t n = wanted_.size() + 1;  // and the last tick
  tick.reserve(n);
  world_from_base.reserve(n);
  q_rad.reserve(n * static_cast<std::size_t>(dofs));
  com_m.reserve(n);
  push_N.reserve(n);
  last_q_.resize(dofs);
}

void DracoPoseTrace::record(std::int64_t i, const Eigen::Isometry3d& base, const Eigen::VectorXd& q,
                            const Eigen::Vector3d& com, double push_N_now) {
  tick.push_back(i);
  world_from_base.push_back(base);
  q_rad.insert(q_rad.end(), q.data(), q.data() + n_dofs);
  com_m.push_back(com);
  push_N.push_back(push_N_now);
}

void DracoPoseTrace::push(std::int64_t i, const Eigen::Isometry3d& base, const Eigen::VectorXd& q,
                          const Eigen::Vector3d& com, double push_N_now) {
  while (next_ < wanted_.size() && wanted_[next_] < i) ++next_;
  if (next_ < wanted_.size() && wanted_[next_] == i) {
    record(i, base, q, com, push_N_now);
    ++next_;
    last_tick_ = -1;
    return;
  }
  last_tick_ = i;
  last_base_ = base;
  last_q_ = q.head(n_dofs);
  last_com_ = com;
  last_push_ = push_N_now;
}

void DracoPoseTrace::finish(std::int64_t steps_run) {
  steps = steps_run;
  if (last_tick_ >= 0 && (tick.empty() || tick.back() < last_tick_)) {
    record(last_tick_, last_base_, last_q_, last_com_, last_push_);
  }
  last_tick_ = -1;
}

std::size_t DracoPoseTrace::index_at(double t_s) const {
  if (steps <= 0 || tick.empty()) return 0;
  const double k = std::clamp(std::round(t_s / dt_s), 0.0, double(steps - 1));
  const auto it = std::lower_bound(tick.begin(), tick.end(), static_cast<std::int64_t>(k));
  return static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - tick.begin(), tick.size() - 1));
}

MediaDefaults draco_media_defaults() {
  MediaDefaults d;
  d.camera_link = "torso";
  d.rig_spacing_m = 1.0;
  d.arrow_key = "render.push_arrow_m_per_N";
  d.arrow_scale = 0.006;
  d.arrow_unit = "m/N";
  return d;
}

DracoSceneBuilder::DracoSceneBuilder(const MediaSpec& m, std::shared_ptr<const physics::RobotModel> mod,
                                     std::size_t cases)
    : media(m), model(std::move(mod)), rig_offsets_m(cases), link_poses(cases) {
  const double span = media.rig_spacing_m * (cases > 0 ? double(cases - 1) : 0.0);
  for (std::size_t i = 0; i < cases; ++i) rig_offsets_m[i] = Eigen::Vector3d(media.rig_spacing_m * double(i) - 0.5 * span, 0.0, 0.0);
  // From the robots' left side (-y), slightly above the torso, far enough to frame every case.
  default_camera.fov_y_deg = media.camera.base.fov_y_deg;
  const double half_height_m = 0.75;
  const double half_width_m = 0.5 * span + 0.5;
  const double tan_half = std::tan(default_camera.fov_y_deg * M_PI / 360.0);
  const double aspect = double(media.video.width) / media.video.height;
  const double dist = std::max(half_height_m / tan_half, half_width_m / (tan_half * aspect)) * 1.15;
  default_camera.target_m = Eigen::Vector3d(0.0, 0.0, 0.55);
  default_camera.eye_m = Eigen::Vector3d(0.25 * dist, -dist, 0.55 + 0.3 * dist);
  if (media.camera.mode == render::CameraRig::Mode::Track) {
    track_link = model->require_link(media.camera_link, "render.camera.link");
  }
}

void DracoSceneBuilder::build(const std::vector<const DracoPoseTrace*>& traces, double t_s, render::Scene& scene) {
  scene.items.clear();
  scene.markers.clear();
  scene.arrows.clear();
  scene.ground_half_size_m = 4.0 + media.rig_spacing_m * double(traces.size());
  for (std::size_t i = 0; i < traces.size() && i < link_poses.size(); ++i) {
    const DracoPoseTrace& tr = *traces[i];
    if (tr.ticks() == 0 || tr.tick.empty()) continue;
    const std::size_t k = tr.index_at(t_s);
    Eigen::Isometry3d root = tr.world_from_base[k];
    root.translation() += rig_offsets_m[i];
    q_scratch = Eigen::Map<const Eigen::VectorXd>(tr.q_rad.data() + k * tr.n_dofs, tr.n_dofs);
    physics::forward_kinematics(*model, root, q_scratch, link_poses[i]);
    render::add_robot(scene, *model, link_poses[i]);
    const Eigen::Vector3d com = tr.com_m[k] + rig_offsets_m[i];
    scene.markers.push_back({com, 0.035, {0.15, 0.8, 0.25, 1.0}});  // Fig. 9's centre-of-mass ball
    const double push = tr.push_N[k];
    if (std::abs(push) > 1e-9 && media.arrow_scale > 0.0) {
      // Along the vertical through the centre of mass, pointing the way the push acts, its tip
      // just clear of the ball.
      const Eigen::Vector3d v(0.0, 0.0, push * media.arrow_scale);
      const Eigen::Vector3d dir = v.normalized();
      scene.arrows.push_back({com - v - dir * 0.05, v, 0.01, {0.9, 0.1, 0.1, 1.0}});
    }
  }
  const std::size_t ci = std::min<std::size_t>(static_cast<std::size_t>(media.camera_case), link_poses.size() - 1);
  // Track: eye 2.6 m to the side, the view centred 0.35 m below the tracked link (the torso: mid-robot).
  scene.camera = media_camera(media, default_camera, t_s, track_link, link_poses[ci], Eigen::Vector3d(0.5, -2.6, 0.2),
                              Eigen::Vector3d(0.0, 0.0, -0.35));
}

void write_draco_figures(RunContext& ctx, const MediaSpec& media, const std::string& hip_name,
                         const std::string& knee_name, const std::vector<std::string>& loop_names,
                         const std::vector<DracoCurves>& curves) {
  if (!ctx.out || !ctx.options.figures || curves.empty()) return;
  const bool impulse = !curves[0].t_s.empty();
  const bool loops = !curves[0].loop_dq_rad.empty() && !curves[0].loop_dq_rad[0].empty();
  if (!impulse && !loops) return;
  const std::string dir = ctx.out->path("figures/x");  // creates figures/
  const std::string stem = dir.substr(0, dir.size() - 1);
  auto series = [&](const DracoCurves& c, const std::vector<double>& x, const std::vector<double>& y) {
    render::Series s;
    s.label = c.label;
    s.rgba = c.rgba;
    s.style = c.dashed ? render::Series::Style::Dashed : render::Series::Style::Solid;
    s.width_px = 1.4;
    s.x = x;
    s.y = y;
    return s;
  };
  std::vector<FigureFile> files;
  if (impulse) {
    render::Figure f;
    f.width_px = media.figure_width_px;
    f.height_px = media.figure_height_px;
    f.title = "Impulse in the torso-pitch command (Fig. 7)";
    f.rows = 2;
    f.axes.resize(2);
    f.axes[0].x = {"time after the impulse [s]", false, std::nullopt, std::nullopt};
    f.axes[0].y = {hip_name + " response [rad]", false, std::nullopt, std::nullopt};
    f.axes[1].x = f.axes[0].x;
    f.axes[1].y = {knee_name + " response [rad]", false, std::nullopt, std::nullopt};
    f.axes[1].legend = false;
    for (const DracoCurves& c : curves) {
      f.axes[0].series.push_back(series(c, c.t_s, c.hip_rad));
      f.axes[1].series.push_back(series(c, c.t_s, c.knee_rad));
    }
    files.push_back({std::move(f), stem + "impulse"});
  }
  if (loops) {
    render::Figure f;
    f.width_px = media.figure_width_px;
    f.height_px = media.figure_height_px;
    f.title = "Low-level torque over displacement, last push cycle (Fig. 8)";
    const int n = static_cast<int>(loop_names.size());
    f.cols = n % 2 == 0 ? 2 : 1;
    f.rows = n / f.cols;
    f.axes.resize(static_cast<std::size_t>(n));
    for (int a = 0; a < n; ++a) {
      render::Axes& ax = f.axes[a];
      ax.title = loop_names[a];
      ax.x = {"q_des - q [rad]", false, std::nullopt, std::nullopt};
      ax.y = {"tau_LL [N m]", false, std::nullopt, std::nullopt};
      ax.legend = a == 0;
      for (const DracoCurves& c : curves) {
        if (a < static_cast<int>(c.loop_dq_rad.size())) ax.series.push_back(series(c, c.loop_dq_rad[a], c.loop_tau_Nm[a]));
      }
      ax.legend_pos = render::least_crowded_corner(ax);  // off the loops
    }
    files.push_back({std::move(f), stem + "loops"});
  }
  write_figure_files(files, media.font_path, ctx.options.jobs);
}

Eigen::Vector4d draco_case_rgba(const DracoSpec& spec, int ci) {
  const DracoCase& dc = spec.cases[static_cast<std::size_t>(ci)];
  const std::vector<std::size_t> hues = draco_hues(spec);
  std::size_t hue = 0, shade = 0;
  for (std::size_t c = 0; c < spec.controllers.size(); ++c) {
    if (spec.controllers[c].name == dc.controller) hue = hues[c];
  }
  for (std::size_t p = 0; p < spec.payloads_kg.size(); ++p) {
    if (spec.payloads_kg[p] == dc.payload_kg) shade = p;
  }
  return render::case_rgba(hue, render::shade_of(shade, spec.payloads_kg.size()));
}

void write_draco_media(RunContext& ctx, const MediaSpec& media, double duration_s,
                       std::shared_ptr<const physics::RobotModel> model,
                       const std::vector<std::string>& labels, const std::vector<Eigen::Vector4d>& label_rgba,
                       const std::vector<const DracoPoseTrace*>& traces) {
  const bool video = ctx.out && ctx.options.video;
  const bool snapshot = ctx.options.snapshot_time_s.has_value();
  if (!video && !snapshot) return;
  if (snapshot) check_snapshot_time(*ctx.options.snapshot_time_s, duration_s);
  if (traces.empty()) return;
  if (media.camera.mode == render::CameraRig::Mode::Track) {
    if (media.camera_case >= static_cast<int>(traces.size())) {
      throw InputError("render.camera.case: expected a case index below " + std::to_string(traces.size()));
    }
  }
  render::Font font(media.font_path);
  std::unique_ptr<render::GlContext> gl = render::create_osmesa_context();
  DracoSceneBuilder builder(media, model, traces.size());
  const int w = media.video.width, h = media.video.height;
  auto caption = [&](double t_s, const render::Scene& scene, render::Image& frame) {
    const int fs = std::max(10, h / 30);
    char buf[96];
    std::snprintf(buf, sizeof buf, "t = %6.2f s", t_s);
    render::draw_text(frame, font, buf, fs * 0.8, fs * 1.5, fs, {0.1, 0.1, 0.12, 1.0});
    const double push = traces[0]->push_N.empty() ? 0.0 : traces[0]->push_N[traces[0]->index_at(t_s)];
    if (std::abs(push) > 1e-9) {
      std::snprintf(buf, sizeof buf, "push %+6.1f N", push);
      render::draw_text(frame, font, buf, fs * 0.8, fs * 2.9, fs, {0.75, 0.1, 0.1, 1.0});
    }
    if (media.camera.mode == render::CameraRig::Mode::Track) return;
    for (std::size_t i = 0; i < traces.size(); ++i) {
      const Eigen::Vector3d above = builder.rig_offsets_m[i] + Eigen::Vector3d(0.0, 0.0, 1.15);
      const Eigen::Vector3d px = render::project_to_pixel(scene.camera, w, h, above);
      if (px.z() < -1.0 || px.z() > 1.0) continue;
      std::string label = i < labels.size() ? labels[i] : "case " + std::to_string(i);
      const DracoPoseTrace& tr = *traces[i];
      if (tr.ticks() > 0 && t_s > static_cast<double>(tr.ticks() - 1) * tr.dt_s + 1e-9) label += " (fell)";
      const int lfs = std::max(9, h / 40);
      const Eigen::Vector4d rgba = i < label_rgba.size() ? label_rgba[i] : render::case_rgba(i);
      render::draw_text(frame, font, label, px.x() - 0.5 * font.text_width(label, lfs), px.y(), lfs, rgba);
    }
  };

  render_media(ctx, media, duration_s, *gl, [&](double t, render::Scene& scene) { builder.build(traces, t, scene); },
               caption);
}

}  // namespace phd::exp
