// SPDX-License-Identifier: BSD-3-Clause
#include "experiments/media.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "experiments/experiment.h"
#include "physics/errors.h"
#include "physics/input_file.h"
#include "render/font.h"
#include "render/scene_renderer.h"

namespace phd::exp {
namespace {

Eigen::Vector3d read_vec3(Config& c, const KeyTable& t, const std::string& key) {
  const std::vector<double> v = c.numbers(t, key);
  return {v[0], v[1], v[2]};
}

// The font must exist and be a regular file of a bounded size.
void check_font(Config& c, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    const bool shipped_default = path == render::kDefaultFontPath;
    c.fail("render.font", "an existing TrueType font file (" + path + " not found" +
                              (shipped_default ? std::string("; install fonts-dejavu-core") : std::string()) + ")");
  }
  try {
    physics::check_regular_file(path, physics::kMaxFontFileBytes, "font file");
  } catch (const InputError& e) {
    c.fail("render.font", std::string("a TrueType font file (") + e.what() + ")");
  }
}

// Size, frame rate, anti-aliasing, shadows, preset, font: the frame and the encoder.
void read_frame_settings(Config& c, const KeyTable& t, MediaSpec& m) {
  // Checked as 64-bit integers before narrowing to int (2^32 + 1280 must not pass as 1280).
  const std::int64_t width = c.integer(t, "render.width");
  const std::int64_t height = c.integer(t, "render.height");
  if (width % 2) c.fail("render.width", "an even size in pixels (the H.264 video needs it)");
  if (height % 2) c.fail("render.height", "an even size in pixels (the H.264 video needs it)");
  m.video.width = static_cast<int>(width);
  m.video.height = static_cast<int>(height);
  m.video.fps = static_cast<int>(c.integer(t, "render.fps"));
  // Anti-aliasing: FXAA by default (on llvmpipe 4x MSAA costs several times more for the video); an
  // msaa_samples key alone keeps its old meaning (multisampling, 1 = none).
  const bool has_aa = c.has("render.antialiasing"), has_msaa = c.has("render.msaa_samples");
  const std::string aa = c.text(t, "render.antialiasing", {.def = std::string(has_msaa && !has_aa ? "msaa" : "fxaa")});
  m.fxaa = aa == "fxaa";
  m.msaa_samples = 1;
  if (aa == "msaa") {
    m.msaa_samples = static_cast<int>(c.integer(t, "render.msaa_samples"));  // 1: off
  } else if (has_msaa) {
    c.fail("render.msaa_samples", "no value with render.antialiasing = \"" + aa + "\" (it applies only to \"msaa\")");
  }
  m.shadows = c.flag(t, "render.shadows");
  m.video.preset = c.text(t, "render.video_preset");
  m.font_path = c.text(t, "render.font");
  // A relative font is found as the URDF is (where --set gave it, beside the file, in the data folder).
  if (!std::filesystem::path(m.font_path).is_absolute()) m.font_path = resolve_data_path(c, "render.font", m.font_path);
  check_font(c, m.font_path);
}

void read_camera(Config& c, const KeyTable& t, MediaSpec& m) {
  const std::string mode = c.text(t, "render.camera.mode");
  m.camera.mode = mode == "fixed" ? render::CameraRig::Mode::Fixed
                  : mode == "orbit" ? render::CameraRig::Mode::Orbit
                                    : render::CameraRig::Mode::Track;
  // eye/target default to a view framing all rigs (set when the rigs are known: NaN marks "default").
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  m.camera.base.eye_m = c.has("render.camera.eye_m") ? read_vec3(c, t, "render.camera.eye_m") : nan;
  m.camera.base.target_m = c.has("render.camera.target_m") ? read_vec3(c, t, "render.camera.target_m") : nan;
  m.camera.base.fov_y_deg = c.number(t, "render.camera.fov_deg");
  if (m.camera.mode == render::CameraRig::Mode::Orbit) m.camera.orbit_period_s = c.number(t, "render.camera.orbit_period_s");
  if (m.camera.mode == render::CameraRig::Mode::Track) {
    m.camera_link = c.text(t, "render.camera.link");
    // Up to the case-count bound; an index past the last case is refused where the cases are known.
    m.camera_case = static_cast<int>(c.integer(t, "render.camera.case"));
  }
}

}  // namespace

MediaSpec read_media_spec(Config& c, const KeyTable& t, const MediaDefaults& d) {
  MediaSpec m;
  read_frame_settings(c, t, m);
  m.arrow_scale = c.number(t, d.arrow_key);
  m.rig_spacing_m = c.number(t, "render.rig_spacing_m");
  m.figure_width_px = static_cast<int>(c.integer(t, "render.figure_width"));
  m.figure_height_px = static_cast<int>(c.integer(t, "render.figure_height"));
  read_camera(c, t, m);
  return m;
}

MediaSpec read_media_spec(Config& c, const MediaDefaults& d) {
  const KeyTable table("render", media_keys(d));
  return read_media_spec(c, table, d);
}

void check_snapshot_time(double t_s, double duration_s) {
  if (!(t_s >= 0.0 && t_s <= duration_s)) {
    throw InputError("--time " + std::to_string(t_s) + ": expected a time in [0, " + std::to_string(duration_s) +
                     "] s (sim.duration_s)");
  }
}

std::string media_progress_bar(double fraction) {
  const int n = 24, full = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * n));
  std::string bar(1, '[');  // piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string(...)
  bar.append(static_cast<std::size_t>(full), '#');
  bar.append(static_cast<std::size_t>(n - full), '.');
  bar.push_back(']');
  return bar;
}

std::vector<std::int64_t> media_frame_ticks(const MediaSpec& media, const RunContext& ctx, double dt_s,
                                            double duration_s, std::int64_t max_tick) {
  std::vector<std::int64_t> ticks;
  if (max_tick < 0) return ticks;
  auto add = [&](double t_s) { ticks.push_back(std::clamp<std::int64_t>(std::llround(t_s / dt_s), 0, max_tick)); };
  if (ctx.options.snapshot_time_s) add(*ctx.options.snapshot_time_s);
  if (ctx.out && ctx.options.video) {
    const std::int64_t frames = static_cast<std::int64_t>(std::floor(duration_s * media.video.fps + 1e-9));
    for (std::int64_t k = 0; k < frames; ++k) add(static_cast<double>(k) / media.video.fps);
  }
  std::sort(ticks.begin(), ticks.end());
  ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
  return ticks;
}

render::Camera media_camera(const MediaSpec& media, const render::Camera& default_camera, double t_s, int track_link,
                            const std::vector<Eigen::Isometry3d>& tracked_link_poses,
                            const Eigen::Vector3d& track_eye_offset_m, const Eigen::Vector3d& track_target_offset_m) {
  const bool track = media.camera.mode == render::CameraRig::Mode::Track;
  render::CameraRig rig = media.camera;
  if (!rig.base.eye_m.allFinite()) rig.base.eye_m = track ? track_eye_offset_m : default_camera.eye_m;
  if (!rig.base.target_m.allFinite()) rig.base.target_m = track ? track_target_offset_m : default_camera.target_m;
  if (!track) return rig.at(t_s, {});
  rig.track_link = track_link;
  return rig.at(t_s, tracked_link_poses);
}

namespace {

void write_video(RunContext& ctx, const MediaSpec& media, double duration_s, render::SceneRenderer& renderer,
                 const std::function<void(double, render::Scene&)>& build,
                 const std::function<void(double, const render::Scene&, render::Image&)>& overlay) {
  render::Scene scene;
  render::Image frame;
  const int w = media.video.width, h = media.video.height;
  const std::string path = ctx.out->path("video.mp4");
  render::VideoWriter writer(path, media.video);
  if (!writer.is_h264()) std::fprintf(stderr, "phdlab: no H.264 encoder in this FFmpeg; video.mp4 is MPEG-4 part 2\n");
  const long frames = static_cast<long>(std::floor(duration_s * media.video.fps + 1e-9));
  Progress progress("video", ctx.options.progress);
  for (long n = 0; n < frames; ++n) {
    const double t = double(n) / media.video.fps;  // simulation time of the frame
    build(t, scene);
    renderer.render(scene, w, h, frame);
    overlay(t, scene, frame);
    writer.add_frame_swap(frame);  // no copy: the encoder thread takes these pixels, `frame` gets a free buffer
    if ((n & 7) == 0) {
      throw_if_interrupted();
      progress.update(double(n) / frames, media_progress_bar(double(n) / frames) + " frame " + std::to_string(n) + "/" +
                                              std::to_string(frames) + " (" + writer.codec_name() + ")");
    }
  }
  throw_if_interrupted();
  writer.finish();
  progress.update(1.0, media_progress_bar(1.0) + " " + std::to_string(frames) + " frames");
}

}  // namespace

void render_media(RunContext& ctx, const MediaSpec& media, double duration_s, render::GlContext& gl,
                  const std::function<void(double, render::Scene&)>& build,
                  const std::function<void(double, const render::Scene&, render::Image&)>& overlay) {
  render::RenderSettings rs;
  rs.msaa_samples = media.msaa_samples;
  rs.fxaa = media.fxaa;
  rs.shadows = media.shadows;
  render::SceneRenderer renderer(gl, rs);
  if (ctx.options.snapshot_time_s.has_value()) {
    render::Scene scene;
    render::Image frame;
    const double t = *ctx.options.snapshot_time_s;
    build(t, scene);
    renderer.render(scene, media.video.width, media.video.height, frame);
    overlay(t, scene, frame);
    render::write_png(ctx.options.snapshot_path, frame);
  }
  if (ctx.out && ctx.options.video) write_video(ctx, media, duration_s, renderer, build, overlay);
}

}  // namespace phd::exp
