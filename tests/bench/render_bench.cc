// SPDX-License-Identifier: BSD-3-Clause
// Renderer speed (OSMesa / llvmpipe, this machine): frames per second of the rod scene, wall time per
// second of 30 fps video (render + H.264 encode), and MuJoCo's renderer on a comparable scene; the
// CPU figure rasteriser's ms per shipped-size figure (BM_FigureRaster).
//
//   LP_NUM_THREADS=2 build/bin/phdlab_bench --benchmark_filter=Render
//
// Counters: fps (frames per wall second); wall_s_per_video_s (below 0.5 is "2x faster than real time");
// cpu_ms_per_frame / cpu_s_per_video_s: CPU time of the whole process (all llvmpipe and encoder threads),
// which is less disturbed than wall time when other work shares the machine.
#include <benchmark/benchmark.h>

#include <GL/osmesa.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <ctime>
#include <filesystem>

#include "experiments/rod_media.h"
#include "physics/kinematics.h"
#include "render/figure_raster.h"
#include "render/font.h"
#include "render/gl_context.h"
#include "render/scene_renderer.h"
#include "render/text_overlay.h"
#include "render/video_writer.h"

#ifdef PHDLAB_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif

namespace {

using namespace phd;

// CPU seconds used by all threads of this process so far.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The machine's CPU time so far, from /proc/stat: all of it and the part a hypervisor gave to other
// guests ("steal"), in clock ticks. On a shared VM the multi-threaded figures below depend on it: a
// benchmark prints steal_pct, the share of the machine's time stolen while it ran.
struct MachineTicks {
  double total = 0, steal = 0;
  static MachineTicks now() {
    MachineTicks t;
    std::ifstream stat("/proc/stat");
    std::string cpu;
    stat >> cpu;
    for (int field = 0; field < 10 && stat; ++field) {
      double v = 0;
      stat >> v;
      t.total += v;
      if (field == 7) t.steal = v;
    }
    return t;
  }
};
double steal_pct(const MachineTicks& a, const MachineTicks& b) {
  const double total = b.total - a.total;
  return total > 0 ? 100.0 * (b.steal - a.steal) / total : 0.0;
}

// One rod rig on its pedestal, q = 0.3 rad, COM ball and disturbance arrow (the golden-test scene).
render::Scene single_rod_scene() {
  const physics::RobotModel model = physics::load_urdf(std::string(PHDLAB_SOURCE_DATA_DIR) + "/assets/rod/rod.urdf");
  static auto keep = std::make_shared<physics::RobotModel>(model);  // keeps mesh data alive
  std::vector<Eigen::Isometry3d> poses;
  Eigen::VectorXd q(1);
  q[0] = 0.3;
  physics::forward_kinematics(*keep, render::stand_on_ground(*keep), q, poses);
  render::Scene s;
  render::add_robot(s, *keep, poses);
  s.markers.push_back({poses[1] * Eigen::Vector3d(0.45, 0, 0), 0.03, {0.15, 0.8, 0.25, 1.0}});
  s.arrows.push_back({poses[3].translation() + Eigen::Vector3d(0, 0, 0.06), {0, 0, 0.2}, 0.008, {0.9, 0.1, 0.1, 1}});
  s.camera.eye_m = {0.62, -0.85, 0.6};
  s.camera.target_m = {0.24, 0.05, 0.2};
  s.camera.fov_y_deg = 40.0;
  return s;
}

// Anti-aliasing argument of the benchmarks: -1 the RenderSettings default, 0 none, 1 FXAA, n >= 2 n x MSAA.
render::RenderSettings settings_for(std::int64_t aa, std::int64_t shadows) {
  render::RenderSettings rs;
  if (aa >= 0) {
    rs.fxaa = aa == 1;
    rs.msaa_samples = aa >= 2 ? static_cast<int>(aa) : 1;
  }
  if (shadows >= 0) rs.shadows = shadows != 0;
  return rs;
}

void BM_RenderRodScene(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  auto ctx = render::create_osmesa_context();
  render::RenderSettings rs = settings_for(state.range(2), state.range(3));
  rs.reuse_background = state.range(4) != 0;
  render::SceneRenderer renderer(*ctx, rs);
  const render::Scene scene = single_rod_scene();
  render::Image img;
  renderer.render(scene, w, h, img);  // warm-up: shader JIT
  const double cpu0 = process_cpu_s();
  const MachineTicks t0 = MachineTicks::now();
  for (auto _ : state) {
    renderer.render(scene, w, h, img);
    benchmark::DoNotOptimize(img.rgba.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * (process_cpu_s() - cpu0) / double(state.iterations());
  state.counters["steal_pct"] = steal_pct(t0, MachineTicks::now());
  state.SetLabel(rs.describe() + (rs.reuse_background ? ", background kept" : ", full redraw") + ", readback; " +
                 ctx->description());
}
// Args: width, height, anti-aliasing (-1 default, 0 none, 1 FXAA, n >= 2 MSAA), shadows (-1 default, 0, 1),
// background reuse (0: every frame drawn whole, as for a single snapshot or a moving camera; 1: the
// RenderSettings default, which redraws only the items' rectangle here since the camera stays put).
BENCHMARK(BM_RenderRodScene)->Args({640, 480, -1, -1, 0})->Args({1280, 720, -1, -1, 0})
    ->Args({640, 480, -1, -1, 1})->Args({1280, 720, -1, -1, 1})->Args({640, 480, 4, 1, 0})
    ->Args({640, 480, 2, 1, 0})->Args({640, 480, 0, 1, 0})->Args({640, 480, 0, 0, 0})->Args({1280, 720, 0, 0, 0})
    ->Args({640, 480, 4, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

// A figure of the shipped size and kind (rod_chirp's bode.png: 1100x800, magnitude on log-log axes over
// phase): 4 measured series of 4000 noisy points each, 4 dashed fits, legend, minor grid.
render::Figure shipped_size_figure() {
  render::Figure f;
  f.width_px = 1100;
  f.height_px = 800;
  f.title = "receptance of the rod, measured (solid) and fitted (dashed)";
  f.rows = 2;
  f.axes.resize(2);
  f.axes[0].x = {"frequency [Hz]", true, std::nullopt, std::nullopt};
  f.axes[0].y = {"|q / tau| [rad/(N m)]", true, std::nullopt, std::nullopt};
  f.axes[0].legend_pos = render::Axes::LegendPos::BottomLeft;
  f.axes[1].x = f.axes[0].x;
  f.axes[1].y = {"phase [deg]", false, std::nullopt, std::nullopt};
  f.axes[1].legend = false;
  const Eigen::Vector4d colors[] = {{0.05, 0.25, 0.70, 1}, {0.35, 0.65, 0.98, 1}, {0.75, 0.10, 0.08, 1}, {0.98, 0.55, 0.20, 1}};
  for (int c = 0; c < 4; ++c) {
    const double fn_hz = c % 2 == 0 ? 1.6 : 0.65, zeta = 0.1 + 0.05 * c;
    render::Series mag, phase, fit;
    mag.label = "case " + std::to_string(c);
    mag.rgba = phase.rgba = fit.rgba = colors[c];
    fit.style = render::Series::Style::Dashed;
    for (int i = 0; i < 4000; ++i) {
      const double f_hz = 0.05 * std::pow(100.0, i / 3999.0), r = f_hz / fn_hz;
      const double noise = 1.0 + 0.3 * r * std::sin(i * 1.7 + c) * std::sin(i * 0.31);
      const double h = 0.05 / std::hypot(1.0 - r * r, 2.0 * zeta * r);
      mag.x.push_back(f_hz);
      mag.y.push_back(h * noise);
      phase.x.push_back(f_hz);
      phase.y.push_back(-std::atan2(2.0 * zeta * r, 1.0 - r * r) * 180.0 / M_PI + 20.0 * (noise - 1.0));
      if (i % 40 == 0) {
        fit.x.push_back(f_hz);
        fit.y.push_back(h);
      }
    }
    f.axes[0].series.push_back(mag);
    f.axes[0].series.push_back(fit);
    f.axes[1].series.push_back(phase);
  }
  return f;
}

// ms per shipped-size figure on the CPU (render/figure_raster.h), one thread. Arg 0: rasterize_drawing
// of the laid-out Drawing alone; 1: write_figure, i.e. layout, rasterising, PNG and SVG files.
void BM_FigureRaster(benchmark::State& state) {
  render::Font font;
  const render::Figure fig = shipped_size_figure();
  const render::Drawing d = render::layout_figure(fig, font);
  const std::string stem = (std::filesystem::temp_directory_path() / "phdlab_bench_figure").string();
  for (auto _ : state) {
    if (state.range(0) == 0) {
      const render::Image img = render::rasterize_drawing(d, font);
      benchmark::DoNotOptimize(img.rgba.data());
    } else {
      render::write_figure(font, fig, stem);
    }
  }
  if (state.range(0) != 0) {
    state.counters["png_kB"] = double(std::filesystem::file_size(stem + ".png")) / 1e3;
    std::filesystem::remove(stem + ".png");
    std::filesystem::remove(stem + ".svg");
  }
  state.SetLabel(state.range(0) == 0 ? "1100x800 bode-like figure, raster only" : "1100x800 bode-like figure, layout + raster + PNG + SVG");
}
BENCHMARK(BM_FigureRaster)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The rod_chirp video: 4 rigs, captions, H.264 encode; one iteration = one video of kVideoSeconds at
// 30 fps, opened, filled and finished (a 1 s video also pays x264's start-up and the flush of its
// 10-frame lookahead, amortised over a real experiment's tens of seconds).
constexpr int kVideoSeconds = 5;
void BM_RenderRodVideo(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  exp::RodSpec spec;
  spec.dt_s = 1e-3;
  spec.urdf_path = std::string(PHDLAB_SOURCE_DATA_DIR) + "/assets/rod/rod.urdf";
  std::vector<exp::RodMediaTrace> traces(4);
  std::vector<std::shared_ptr<const physics::RobotModel>> models;
  for (int i = 0; i < 4; ++i) {
    exp::RodCase c;
    c.name = "case" + std::to_string(i);
    c.tip_mass_kg = i % 2 ? 4.56 : 0.66;
    spec.cases.push_back(c);
    models.push_back(exp::load_rod_model(spec, c.tip_mass_kg));
    traces[i].steps = kVideoSeconds * 1000 + 100;
    for (int k = 0; k < traces[i].steps; ++k) {
      traces[i].frame_ticks.push_back(k);
      traces[i].frame_q_rad.push_back(0.08 * std::sin(2 * M_PI * 1.5 * k * 1e-3 + i));
      traces[i].frame_tau_chirp_Nm.push_back(0.3 * std::sin(2 * M_PI * 1.5 * k * 1e-3));
    }
  }
  exp::MediaSpec media;
  media.video.width = w;
  media.video.height = h;
  media.font_path = render::kDefaultFontPath;
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  media.camera.base.eye_m = media.camera.base.target_m = nan;
  exp::RodSceneBuilder builder(spec, media, models);
  std::vector<const exp::RodMediaTrace*> tp;
  for (auto& t : traces) tp.push_back(&t);
  auto ctx = render::create_osmesa_context();
  const render::RenderSettings rs = settings_for(state.range(2), state.range(3));
  render::SceneRenderer renderer(*ctx, rs);
  const bool encode = state.range(4) != 0;
  media.video.queue_frames = state.range(4) == 1 ? 0 : media.video.queue_frames;
  if (const char* preset = std::getenv("PHDLAB_BENCH_PRESET")) media.video.preset = preset;
  render::Font font;
  render::Scene scene;
  render::Image frame;
  const std::string path = (std::filesystem::temp_directory_path() / "phdlab_bench_video.mp4").string();
  std::string codec;
  renderer.render(scene, w, h, frame);  // warm-up: shader JIT
  const double cpu0 = process_cpu_s();
  const MachineTicks t0 = MachineTicks::now();
  for (auto _ : state) {
    std::unique_ptr<render::VideoWriter> writer;
    if (encode) writer = std::make_unique<render::VideoWriter>(path, media.video);
    for (int n = 0; n < 30 * kVideoSeconds; ++n) {
      builder.build(tp, n / 30.0, scene);
      renderer.render(scene, w, h, frame);
      render::draw_text(frame, font, "t = 0.00 s", 20, 40, h / 30, {0, 0, 0, 1});
      if (writer) writer->add_frame_swap(frame);
    }
    if (writer) {
      writer->finish();
      codec = writer->codec_name() + " " + media.video.preset +
              (media.video.queue_frames > 0 ? ", encoder thread (" + std::to_string(media.video.queue_frames) +
                                                  " frames queued)"
                                            : ", encoded in line");
    }
  }
  std::filesystem::remove(path);
  state.counters["wall_s_per_video_s"] =
      benchmark::Counter(double(state.iterations() * kVideoSeconds), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["cpu_s_per_video_s"] = (process_cpu_s() - cpu0) / double(state.iterations() * kVideoSeconds);
  state.counters["steal_pct"] = steal_pct(t0, MachineTicks::now());
  state.SetLabel(std::to_string(kVideoSeconds) + " s videos, 4 rigs, " + rs.describe() + ", " + (encode ? codec : std::string("render only, no encode")));
}
// Args: width, height, anti-aliasing and shadows as BM_RenderRodScene, encode (0: render only, 1: encode
// on the rendering thread, 2: VideoSettings default, an encoder thread). PHDLAB_BENCH_PRESET=ultrafast
// etc. overrides the x264 preset.
BENCHMARK(BM_RenderRodVideo)->Args({1280, 720, -1, -1, 2})->Args({640, 480, -1, -1, 2})
    ->Args({1280, 720, 4, 1, 1})->Args({1280, 720, 4, 1, 2})->Args({1280, 720, 1, 1, 1})->Args({1280, 720, 1, 1, 2})
    ->Args({1280, 720, 1, 1, 0})->Args({1280, 720, 4, 1, 0})->Args({1280, 720, 0, 1, 0})->Args({1280, 720, 0, 0, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

#ifdef PHDLAB_HAVE_MUJOCO
// MuJoCo 2.2's renderer on a comparable scene: a rod on a pedestal over a ground plane, through an
// OSMesa compatibility-profile context (MuJoCo uses fixed-function GL). range(2): 1 = MuJoCo defaults
// (4x multisampling, shadows, reflections), 0 = those off.
const char* kRodMjcf = R"(
<mujoco>
  <visual><global offwidth="1280" offheight="720"/><quality offsamples="4" shadowsize="4096"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512" rgb1=".8 .8 .8" rgb2=".7 .7 .7"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance=".2"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom type="plane" size="3 3 .1" material="grid"/>
    <geom type="box" pos="0 0 .165" size=".06 .06 .15" rgba=".62 .64 .68 1"/>
    <geom type="cylinder" pos="0 0 .33" size=".05 .03" euler="90 0 0" rgba=".62 .64 .68 1"/>
    <body pos="0 .08 .33">
      <joint type="hinge" axis="0 1 0"/>
      <geom type="cylinder" fromto="0 0 0 .5 0 0" size=".012" rgba=".15 .35 .75 1"/>
      <geom type="cylinder" pos=".5 0 0" size=".04 .03" euler="90 0 0" rgba=".85 .45 .1 1"/>
    </body>
  </worldbody>
</mujoco>)";

void BM_RenderMuJoCoRod(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const bool defaults = state.range(2) != 0;
  std::vector<unsigned char> buf(16 * 16 * 4);
  OSMesaContext osm = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!osm || !OSMesaMakeCurrent(osm, buf.data(), GL_UNSIGNED_BYTE, 16, 16)) {
    state.SkipWithError("OSMesa compat context failed");
    return;
  }
  char err[1000] = "";
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "rod.xml", static_cast<int>(std::strlen(kRodMjcf)));
  std::memcpy(vfs.filedata[vfs.nfile - 1], kRodMjcf, std::strlen(kRodMjcf));
  mjModel* m = mj_loadXML("rod.xml", &vfs, err, sizeof err);
  mj_deleteVFS(&vfs);
  if (!m) {
    state.SkipWithError(err);
    return;
  }
  if (!defaults) m->vis.quality.offsamples = 0;
  mjData* d = mj_makeData(m);
  d->qpos[0] = 0.3;
  mj_forward(m, d);
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  mjv_defaultScene(&scn);
  mjv_defaultCamera(&cam);
  mjv_defaultOption(&opt);
  mjr_defaultContext(&con);
  mjv_makeScene(m, &scn, 1000);
  mjr_makeContext(m, &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  if (!defaults) {
    scn.flags[mjRND_SHADOW] = 0;
    scn.flags[mjRND_REFLECTION] = 0;
  }
  cam.lookat[0] = 0.24;
  cam.lookat[1] = 0.05;
  cam.lookat[2] = 0.2;
  cam.distance = 1.2;
  cam.azimuth = 120;
  cam.elevation = -20;
  std::vector<unsigned char> rgb(static_cast<size_t>(w) * h * 3);
  const mjrRect viewport{0, 0, w, h};
  for (int i = 0; i < 3; ++i) {  // warm-up: shader JIT, texture upload
    mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    mjr_render(viewport, &scn, &con);
    mjr_readPixels(rgb.data(), nullptr, viewport, &con);
  }
  for (auto _ : state) {
    mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    mjr_render(viewport, &scn, &con);
    mjr_readPixels(rgb.data(), nullptr, viewport, &con);
    benchmark::DoNotOptimize(rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(defaults ? "MuJoCo 2.2 defaults: 4x MSAA, shadows, reflections" : "MuJoCo 2.2: no MSAA/shadows/reflections");
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  mj_deleteData(d);
  mj_deleteModel(m);
  OSMesaDestroyContext(osm);
}
BENCHMARK(BM_RenderMuJoCoRod)->Args({640, 480, 1})->Args({640, 480, 0})->Args({1280, 720, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

}  // namespace
