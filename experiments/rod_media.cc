// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/rod_media.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "experiments/figure_files.h"
#include "physics/errors.h"
#include "physics/kinematics.h"
#include "physics/single_dof.h"
#include "render/font.h"
#include "render/gl_context.h"
#include "render/palette.h"
#include "render/scene_renderer.h"
#include "render/text_overlay.h"
#include "physics/input_file.h"

namespace phd::exp {
namespace {

}  // namespace

Eigen::Vector4d rod_case_rgba(const RodSpec& spec, std::size_t i) {
  std::vector<std::string> controllers;
  std::vector<double> masses;
  for (const RodCase& c : spec.cases) {
    if (std::find(controllers.begin(), controllers.end(), c.controller) == controllers.end()) controllers.push_back(c.controller);
    if (std::find(masses.begin(), masses.end(), c.tip_mass_kg) == masses.end()) masses.push_back(c.tip_mass_kg);
  }
  std::vector<render::LawHue> laws;
  for (const std::string& name : controllers) {
    const auto c = std::find_if(spec.cases.begin(), spec.cases.end(), [&](const RodCase& rc) { return rc.controller == name; });
    const ctrl::ImpedanceType t = c->law.type;
    laws.push_back(t == ctrl::ImpedanceType::Phd ? render::LawHue::kPhd
                   : t == ctrl::ImpedanceType::Pd ? render::LawHue::kPd
                                                   : render::LawHue::kOther);
  }
  const RodCase& c = spec.cases[i];
  const size_t ci = std::find(controllers.begin(), controllers.end(), c.controller) - controllers.begin();
  const size_t mi = std::find(masses.begin(), masses.end(), c.tip_mass_kg) - masses.begin();
  return render::case_rgba(render::controller_hues(laws)[ci], render::shade_of(mi, masses.size()));
}

namespace {

// "PHD, m = 0.66 kg"; with the controller's name when it is not its law's ("PHD phd_matched, m = ..."),
// so two controllers of one law are told apart in a legend.
std::string case_label(const RodCase& c) {
  char buf[160];
  const std::string law = ctrl::to_string(c.law.type);
  std::string ctrl = law;
  for (char& ch : ctrl) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (!c.controller.empty() && c.controller != law) ctrl += " " + c.controller;
  std::snprintf(buf, sizeof buf, "%s, m = %.2f kg", ctrl.c_str(), c.tip_mass_kg);
  return buf;
}

// The loop the run selected (select_loops in rod_experiment.cc: the cycle nearest each wanted frequency)
// for `band` "resonance", else for the wanted frequency f_hz.
const RodLoop* find_loop(const RodCaseResult& r, const std::string& band, double f_hz) {
  for (const RodLoop& l : r.loops) {
    if (band.empty() ? l.band != "resonance" && l.wanted_hz == f_hz : l.band == band) return &l;
  }
  return nullptr;
}

// A receptance of a damped oscillator lags by 0..180 deg; measured noise near -180 deg would wrap to
// +180. Phases are shown in [-270, 90) deg (no cumulative unwrapping, which drifts on noisy bins).
void unwrap_degrees(std::vector<double>& deg) {
  for (double& d : deg) {
    if (d >= 90.0) d -= 360.0;
  }
}

render::Figure bode_figure(const RodSpec& spec, const MediaSpec& media, const std::vector<RodCaseResult>& results) {
  render::Figure f;
  f.width_px = media.figure_width_px;
  f.height_px = media.figure_height_px;
  f.title = "Fig. 5: receptance of the rod, measured (solid) and eq. 13 fit (dashed)";
  f.rows = 2;
  f.axes.resize(2);
  render::Axes& mag = f.axes[0];
  render::Axes& ph = f.axes[1];
  mag.x = {"frequency [Hz]", true, std::nullopt, std::nullopt};
  mag.y = {"|q / τ| [rad/(N m)]", true, std::nullopt, std::nullopt};
  mag.legend_pos = render::Axes::LegendPos::BottomLeft;
  ph.x = mag.x;
  ph.y = {"phase [deg]", false, std::nullopt, std::nullopt};
  ph.legend = false;
  for (size_t i = 0; i < results.size(); ++i) {
    const RodCaseResult& r = results[i];
    if (!r.frf || !r.fit) continue;
    render::Series m, p, fm, fp;
    m.label = case_label(spec.cases[i]);
    m.rgba = p.rgba = fm.rgba = fp.rgba = rod_case_rgba(spec, i);
    m.width_px = p.width_px = 1.6;
    fm.width_px = fp.width_px = 1.4;
    fm.style = fp.style = render::Series::Style::Dashed;
    for (size_t k = 0; k < r.frf->f_hz.size(); ++k) {
      const double fk = r.frf->f_hz[k];
      const std::complex<double> model = r.fit->model(fk);
      m.x.push_back(fk);
      m.y.push_back(std::abs(r.frf->h[k]));
      p.x.push_back(fk);
      p.y.push_back(std::arg(r.frf->h[k]) * 180.0 / M_PI);
      fm.x.push_back(fk);
      fm.y.push_back(std::abs(model));
      fp.x.push_back(fk);
      fp.y.push_back(std::arg(model) * 180.0 / M_PI);
    }
    unwrap_degrees(p.y);
    unwrap_degrees(fp.y);
    mag.series.push_back(std::move(m));
    ph.series.push_back(std::move(p));
    mag.series.push_back(std::move(fm));
    ph.series.push_back(std::move(fp));
  }
  return f;
}

render::Figure loops_figure(const RodSpec& spec, const MediaSpec& media, const std::vector<RodCaseResult>& results) {
  render::Figure f;
  f.width_px = media.figure_width_px * 3 / 2;
  f.height_px = media.figure_height_px * 5 / 8;
  f.title = "Fig. 6 d-f: torque-displacement loops (one chirp cycle per band)";
  std::vector<std::pair<std::string, double>> bands;  // label, frequency (0: the case's resonance)
  double lo = 0.0, hi = 0.0;
  for (double fq : spec.loop_frequencies_hz) {
    if (lo == 0.0 || fq < lo) lo = fq;
    hi = std::max(hi, fq);
  }
  if (lo > 0.0) bands.emplace_back("low band", lo);
  bands.emplace_back("resonance", 0.0);
  if (hi > 0.0 && hi != lo) bands.emplace_back("high band", hi);
  f.cols = static_cast<int>(bands.size());
  for (const auto& [label, fq] : bands) {
    render::Axes ax;
    ax.title = fq > 0.0 ? label + " (≈" + render::tick_label(fq, fq / 10) + " Hz)" : label + " (each case at its own f_n)";
    ax.x = {"displacement q_des − q [rad]", false, std::nullopt, std::nullopt};
    ax.y = {"controller torque [N m]", false, std::nullopt, std::nullopt};
    ax.legend_pos = render::Axes::LegendPos::TopLeft;
    for (size_t i = 0; i < results.size(); ++i) {
      const RodCaseResult& r = results[i];
      if (r.cycles.empty() || !r.fit) continue;
      const RodLoop* loop = find_loop(r, label == "resonance" ? "resonance" : "", fq);
      if (!loop) continue;
      render::Series s;
      char buf[64];
      std::snprintf(buf, sizeof buf, ", %.2f Hz", loop->cycle.f_hz);
      s.label = case_label(spec.cases[i]) + buf;
      s.rgba = rod_case_rgba(spec, i);
      s.x = loop->dq_rad;
      s.y = loop->tau_controller_Nm;
      ax.series.push_back(std::move(s));
    }
    f.axes.push_back(std::move(ax));
  }
  return f;
}

render::Figure timeseries_figure(const RodSpec& spec, const MediaSpec& media, const std::vector<RodCaseResult>& results) {
  render::Figure f;
  f.width_px = media.figure_width_px;
  f.height_px = media.figure_height_px;
  f.title = "Joint angle and torques";
  f.rows = 2;
  f.axes.resize(2);
  f.axes[0].x = {"time [s]", false, std::nullopt, std::nullopt};
  f.axes[0].y = {"q [rad]", false, std::nullopt, std::nullopt};
  f.axes[0].legend_pos = render::Axes::LegendPos::BottomLeft;
  f.axes[1].x = f.axes[0].x;
  f.axes[1].y = {"controller torque (colours as above) [N m]", false, std::nullopt, std::nullopt};
  f.axes[1].legend_pos = render::Axes::LegendPos::BottomLeft;
  for (size_t i = 0; i < results.size(); ++i) {
    const RodMediaTrace& t = results[i].media;
    render::Series q, tau;
    q.label = case_label(spec.cases[i]);
    q.rgba = tau.rgba = rod_case_rgba(spec, i);
    q.width_px = tau.width_px = 1.1;
    q.x = t.q_t_s;
    q.y = t.q_rad;
    tau.x = t.tau_t_s;
    tau.y = t.tau_controller_Nm;
    f.axes[0].series.push_back(std::move(q));
    f.axes[1].series.push_back(std::move(tau));
  }
  if (!results.empty() && spec.excitation != RodExcitation::kNone) {
    render::Series ext;
    ext.label = std::string(to_string(spec.excitation)) + " torque (applied to every case)";
    ext.rgba = {0.45, 0.45, 0.48, 1.0};
    ext.width_px = 1.0;
    ext.x = results[0].media.chirp_t_s;
    ext.y = results[0].media.tau_chirp_Nm;
    f.axes[1].series.insert(f.axes[1].series.begin(), std::move(ext));
  }
  for (render::Axes& ax : f.axes) ax.legend_pos = render::least_crowded_corner(ax);  // off the transient

  return f;
}

}  // namespace

RodSceneBuilder::RodSceneBuilder(const RodSpec& s, const MediaSpec& m,
                                 std::vector<std::shared_ptr<const physics::RobotModel>> mods)
    : spec(s), media(m), models(std::move(mods)) {
  rig_poses.resize(models.size());
  link_poses.resize(models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    rig_poses[i] = render::stand_on_ground(*models[i]);
    rig_poses[i].translation().x() += media.rig_spacing_m * double(i);
  }
  const double span = media.rig_spacing_m * (models.size() > 0 ? double(models.size() - 1) : 0.0);
  const double cx = 0.25 + 0.5 * span;
  default_camera.fov_y_deg = media.camera.base.fov_y_deg;
  const double dist = std::max(1.0, 0.5 * (span + 0.9) / std::tan(default_camera.fov_y_deg * M_PI / 360.0) / 1.5);
  default_camera.target_m = Eigen::Vector3d(cx, 0.0, 0.22);
  default_camera.eye_m = Eigen::Vector3d(cx - 0.1 * dist, -dist, 0.3 + 0.25 * dist);
}

// Centre-of-mass ball and excitation arrow of case i (link_poses[i] set).
void RodSceneBuilder::add_markers(size_t i, double tau, render::Scene& scene) const {
  const physics::RobotModel& model = *models[i];
  // Centre of mass of the moving links (rod and tip), as a ball.
  double m_sum = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (size_t l = 1; l < model.links.size(); ++l) {
    const double m = model.links[l].inertial.mass_kg;
    com += m * (link_poses[i][l] * model.links[l].inertial.link_from_com.translation());
    m_sum += m;
  }
  if (m_sum > 0.0) scene.markers.push_back({com / m_sum, 0.022, {0.15, 0.8, 0.25, 1.0}});
  // The chirp (or impulse) torque as the equivalent force at the tip, pointing at the tip.
  const int tip = model.link_index(spec.tip_link);
  if (tip > 0 && model.num_dofs > 0 && std::abs(tau) > 1e-9 && media.arrow_scale > 0.0) {
    const physics::Joint& j = model.joints[model.dof_joints[physics::rod_dof(model)]];
    const Eigen::Isometry3d world_from_joint = link_poses[i][j.child_link];
    const Eigen::Vector3d axis = world_from_joint.linear() * j.axis;
    const Eigen::Vector3d r = link_poses[i][tip].translation() - world_from_joint.translation();
    const Eigen::Vector3d tangent = axis.cross(r).normalized();
    const Eigen::Vector3d v = tangent * (tau * media.arrow_scale);
    const Eigen::Vector3d dir = v.normalized();
    scene.arrows.push_back({link_poses[i][tip].translation() - v - dir * 0.05, v, 0.007, {0.9, 0.1, 0.1, 1.0}});
  }
}

void RodSceneBuilder::build(const std::vector<const RodMediaTrace*>& traces, double t_s, render::Scene& scene) {
  q_scratch.assign(models.size(), 0.0);
  tau_scratch.assign(models.size(), 0.0);
  for (size_t i = 0; i < models.size(); ++i) {
    const RodMediaTrace& tr = *traces[i];
    const size_t k = tr.frame_at(t_s, spec.dt_s);
    q_scratch[i] = tr.frame_q_rad.empty() ? 0.0 : tr.frame_q_rad[k];
    tau_scratch[i] = tr.frame_tau_chirp_Nm.empty() ? 0.0 : tr.frame_tau_chirp_Nm[k];
  }
  build_state(q_scratch, tau_scratch, t_s, scene);
}

void RodSceneBuilder::build_state(const std::vector<double>& q_rad, const std::vector<double>& tau_ext_Nm, double t_s,
                                  render::Scene& scene) {
  scene.items.clear();
  scene.ground_half_size_m = 4.0 + media.rig_spacing_m * double(models.size());
  scene.markers.clear();
  scene.arrows.clear();
  Eigen::VectorXd q;
  for (size_t i = 0; i < models.size(); ++i) {
    const physics::RobotModel& model = *models[i];
    physics::rod_dof_positions(model, q_rad[i], q);  // <mimic> followers where the joint puts them
    physics::forward_kinematics(model, rig_poses[i], q, link_poses[i]);
    render::add_robot(scene, model, link_poses[i]);
    add_markers(i, tau_ext_Nm[i], scene);
  }
  if (media.camera.mode == render::CameraRig::Mode::Track) {
    const size_t ci = std::min<size_t>(static_cast<size_t>(media.camera_case), models.size() - 1);
    const int link = models[ci]->require_link(media.camera_link, "render.camera.link");
    scene.camera = media_camera(media, default_camera, t_s, link, link_poses[ci], Eigen::Vector3d(0.2, -1.2, 0.45),
                                Eigen::Vector3d::Zero());
  } else {
    scene.camera = media_camera(media, default_camera, t_s, -1, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
}

void write_rod_media(RunContext& ctx, const RodSpec& spec, const MediaSpec& media,
                     const std::vector<RodCaseResult>& results,
                     const std::vector<std::shared_ptr<const physics::RobotModel>>& drawn_models) {
  const bool figures = ctx.out && ctx.options.figures;
  const bool video = ctx.out && ctx.options.video;
  const bool snapshot = ctx.options.snapshot_time_s.has_value();
  if (!figures && !video && !snapshot) return;
  if (snapshot) check_snapshot_time(*ctx.options.snapshot_time_s, spec.duration_s);
  if (figures) {  // drawn on the CPU, on the run's threads: no GL context for a run without video or snapshot
    const std::string dir = ctx.out->path("figures/x");  // creates figures/
    const std::string stem = dir.substr(0, dir.size() - 1);
    std::vector<FigureFile> files;
    if (spec.excitation == RodExcitation::kChirp) {
      files.push_back({bode_figure(spec, media, results), stem + "bode"});
      files.push_back({loops_figure(spec, media, results), stem + "loops"});
    }
    files.push_back({timeseries_figure(spec, media, results), stem + "timeseries"});
    write_figure_files(files, media.font_path, ctx.options.jobs);
  }
  if (!video && !snapshot) return;
  render::Font font(media.font_path);
  std::unique_ptr<render::GlContext> gl = render::create_osmesa_context();

  const std::vector<std::shared_ptr<const physics::RobotModel>>& models = drawn_models;
  std::vector<const RodMediaTrace*> traces;
  for (size_t i = 0; i < spec.cases.size(); ++i) traces.push_back(&results[i].media);
  RodSceneBuilder builder(spec, media, models);
  const int w = media.video.width, h = media.video.height;
  auto caption = [&](double t_s, const render::Scene& scene, render::Image& frame) {
    const int fs = std::max(10, h / 30);
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %6.2f s", t_s);
    render::draw_text(frame, font, buf, fs * 0.8, fs * 1.5, fs, {0.1, 0.1, 0.12, 1.0});
    if (spec.excitation == RodExcitation::kChirp && t_s >= spec.chirp.start_s && t_s <= spec.chirp.start_s + spec.chirp.duration_s) {
      std::snprintf(buf, sizeof buf, "chirp %.2f Hz", spec.chirp.frequency_hz(t_s));
      render::draw_text(frame, font, buf, fs * 0.8, fs * 2.9, fs, {0.75, 0.1, 0.1, 1.0});
    }
    if (media.camera.mode == render::CameraRig::Mode::Track) return;
    for (size_t i = 0; i < models.size(); ++i) {
      const Eigen::Vector3d above = builder.rig_poses[i] * Eigen::Vector3d(0.25, 0.0, 0.22);
      const Eigen::Vector3d px = render::project_to_pixel(scene.camera, w, h, above);
      if (px.z() < -1.0 || px.z() > 1.0) continue;
      const std::string label = case_label(spec.cases[i]);
      const int lfs = std::max(9, h / 40);
      render::draw_text(frame, font, label, px.x() - 0.5 * font.text_width(label, lfs), px.y(), lfs,
                        rod_case_rgba(spec, i));
    }
  };
  render_media(ctx, media, spec.duration_s, *gl, [&](double t, render::Scene& scene) { builder.build(traces, t, scene); },
               caption);
}

}  // namespace phd::exp
