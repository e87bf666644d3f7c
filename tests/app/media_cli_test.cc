// SPDX-License-Identifier: BSD-3-Clause
// phdlab's figure, video and snapshot outputs and their bad-input paths, through the real executable.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "render/image.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(PHDLAB_BIN) + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 512> buf;
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string short_rod() { return std::string(PHDLAB_TEST_DATA_DIR) + "/render/assets/rod_short.toml"; }
std::string tmp(const std::string& name) { return (fs::path(::testing::TempDir()) / name).string(); }

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(MediaCli, FiguresByDefaultVideoOnRequest) {
  const std::string out = tmp("phd_media_run");
  fs::remove_all(out);
  const Result r = run("run " + short_rod() + " --out " + out + " --quiet --video");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"bode", "loops", "timeseries"}) {
    EXPECT_TRUE(fs::exists(out + "/figures/" + f + ".png")) << f;
    EXPECT_TRUE(fs::exists(out + "/figures/" + f + ".svg")) << f;
  }
  ASSERT_TRUE(fs::exists(out + "/video.mp4"));
  EXPECT_GT(fs::file_size(out + "/video.mp4"), 1000u);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  }
  const Result n = run("run " + short_rod() + " --out " + out + " --quiet --no-figures");
  ASSERT_EQ(n.status, 0) << n.output;
  EXPECT_FALSE(fs::exists(out + "/figures"));
  EXPECT_FALSE(fs::exists(out + "/video.mp4"));
  fs::remove_all(out);
}

TEST(MediaCli, SnapshotRendersOneFrame) {
  const std::string png = tmp("phd_snapshot.png");
  fs::remove(png);
  const Result r = run("snapshot " + short_rod() + " --time 1.5 --out " + png);
  ASSERT_EQ(r.status, 0) << r.output;
  const phd::render::Image img = phd::render::read_png(png);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  EXPECT_GT(phd::render::image_stats(img).luma_stddev, 10.0);
  const Result late = run("snapshot " + short_rod() + " --time 99 --out " + png);
  EXPECT_EQ(late.status, 2) << late.output;
  EXPECT_NE(late.output.find("--time"), std::string::npos) << late.output;
}

// DRACO: the cases side by side with their centre-of-mass balls and the push arrow (Fig. 9).
TEST(MediaCli, DracoVideoAndSnapshot) {
  const std::string small =
      " --set sim.duration_s=0.4 --set render.width=320 --set render.height=240 --set render.fps=10";
  const std::string out = tmp("phd_draco_media");
  fs::remove_all(out);
  const Result r = run("run draco_sine_push --out " + out + " --quiet --video --no-figures" + small +
                       " --set disturbance.start_s=0.1");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(out + "/video.mp4"));
  EXPECT_GT(fs::file_size(out + "/video.mp4"), 1000u);
  fs::remove_all(out);
  // Figures by default: Fig. 8 loops for a push (one full cycle at 5 Hz), Fig. 7 responses for an impulse.
  const Result loops = run("run draco_sine_push --out " + out + " --quiet" + small +
                           " --set disturbance.start_s=0.1 --set disturbance.frequency_hz=5 --set disturbance.skip_cycles=0");
  ASSERT_EQ(loops.status, 0) << loops.output;
  EXPECT_TRUE(fs::exists(out + "/figures/loops.png"));
  EXPECT_TRUE(fs::exists(out + "/figures/loops.svg"));
  EXPECT_FALSE(fs::exists(out + "/figures/impulse.png"));
  fs::remove_all(out);
  const Result imp = run("run draco_hip_impulse --out " + out + " --quiet --set sim.duration_s=0.5 --set disturbance.time_s=0.2"
                         " --set 'cases.controllers=[\"phd_phd\"]' --set robot.payloads_kg=[0.0]");
  ASSERT_EQ(imp.status, 0) << imp.output;
  EXPECT_TRUE(fs::exists(out + "/figures/impulse.png"));
  EXPECT_TRUE(fs::exists(out + "/figures/impulse.svg"));
  fs::remove_all(out);

  const std::string png = tmp("phd_draco_snapshot.png");
  fs::remove(png);
  const Result s = run("snapshot draco_sine_push --time 0.3 --out " + png + small + " --set disturbance.start_s=0.1");
  ASSERT_EQ(s.status, 0) << s.output;
  const phd::render::Image img = phd::render::read_png(png);
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  // Robots in the frame: dark feet and joints among the light ground and sky.
  int dark = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      if (0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2] < 60.0) ++dark;
    }
  EXPECT_GT(dark, 200);
  EXPECT_GT(phd::render::image_stats(img).luma_stddev, 10.0);
  // A snapshot simulates only up to its time: the frame of a longer run is the same, pixel for pixel.
  const std::string png_long = tmp("phd_draco_snapshot_long.png");
  const Result l = run("snapshot draco_sine_push --time 0.3 --out " + png_long + small +
                       " --set disturbance.start_s=0.1 --set sim.duration_s=5");
  ASSERT_EQ(l.status, 0) << l.output;
  EXPECT_EQ(phd::render::read_png(png_long).rgba, img.rgba);
  // Tracking the torso (the DRACO default link) works; an unknown link or a late time is bad input.
  const Result track = run("snapshot draco_stand --time 0.2 --out " + png + small +
                           " --set render.camera.mode=\"track\"");
  EXPECT_EQ(track.status, 0) << track.output;
  const Result bad_link = run("snapshot draco_stand --time 0.2 --out " + png + small +
                              " --set render.camera.mode=\"track\" --set render.camera.link=\"tip\"");
  EXPECT_EQ(bad_link.status, 2) << bad_link.output;
  EXPECT_NE(bad_link.output.find("render.camera.link"), std::string::npos) << bad_link.output;
  const Result late = run("snapshot draco_stand --time 9 --out " + png + small);
  EXPECT_EQ(late.status, 2) << late.output;
  EXPECT_NE(late.output.find("--time"), std::string::npos) << late.output;
}

TEST(MediaCli, BadInputIsOneLineAndExitTwo) {
  const std::string out = tmp("phd_media_bad");
  const std::string bad_mesh = std::string(PHDLAB_TEST_DATA_DIR) + "/render/assets/bad_mesh.urdf";
  // A parent that is a regular file cannot hold outputs (a missing folder would simply be created).
  const std::string file = tmp("phd_media_a_file");
  { FILE* f = std::fopen(file.c_str(), "w"); std::fclose(f); }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"run " + short_rod() + " --out " + out + " --set render.font=/nonexistent/Font.ttf", "render.font"},
      {"run " + short_rod() + " --out " + out + " --set render.width=0", "render.width"},
      {"run " + short_rod() + " --out " + out + " --set render.height=0", "render.height"},
      {"run " + short_rod() + " --out " + out + " --set render.antialiasing=smaa", "render.antialiasing"},
      {"run " + short_rod() + " --out " + out + " --set render.antialiasing=4", "render.antialiasing"},
      {"run " + short_rod() + " --out " + out + " --set render.antialiasing=fxaa --set render.msaa_samples=4",
       "render.msaa_samples"},
      {"run " + short_rod() + " --out " + out + " --set render.antialiasing=msaa --set render.msaa_samples=0",
       "render.msaa_samples"},
      {"run " + short_rod() + " --out " + out + " --set render.video_preset=turbo", "render.video_preset"},
      {"run " + short_rod() + " --out " + out + " --set render.video_preset=true", "render.video_preset"},
      // Meshes are read only when a scene is drawn (video, snapshot), before the run starts.
      {"run " + short_rod() + " --out " + out + " --video --set robot.urdf=" + bad_mesh, "not_a_mesh.xyz"},
      {"snapshot " + short_rod() + " --time 1 --out " + out + ".png --set robot.urdf=" + bad_mesh, "not_a_mesh.xyz"},
      {"snapshot " + short_rod() + " --time 1 --out /nonexistent_dir/x.png", "/nonexistent_dir/x.png"},
      {"run " + short_rod() + " --out " + file + "/run", file},
      {"snapshot " + short_rod() + " --time 1 --out " + file + "/x.png", file},
  };
  for (const auto& [args, what] : cases) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_EQ(lines(r.output), 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(out));
}

// Every anti-aliasing choice renders, and the resolved experiment file records the one used.
TEST(MediaCli, AntiAliasingChoicesRenderAndAreRecorded) {
  const std::string png = tmp("phd_snapshot_aa.png");
  for (const std::string set : {"render.antialiasing=fxaa", "render.antialiasing=none", "render.antialiasing=msaa",
                                "render.msaa_samples=2"}) {
    fs::remove(png);
    const Result r = run("snapshot " + short_rod() + " --time 1.5 --out " + png + " --set " + set);
    ASSERT_EQ(r.status, 0) << set << "\n" << r.output;
    EXPECT_GT(phd::render::image_stats(phd::render::read_png(png)).luma_stddev, 10.0) << set;
  }
  const std::string out = tmp("phd_media_aa_run");
  fs::remove_all(out);
  const Result r = run("run " + short_rod() + " --out " + out + " --quiet --no-figures --set render.video_preset=ultrafast");
  ASSERT_EQ(r.status, 0) << r.output;
  std::string resolved;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() == ".toml") {
      std::ifstream f(e.path());
      resolved.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
  }
  EXPECT_NE(resolved.find("antialiasing = \"fxaa\""), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("video_preset = \"ultrafast\""), std::string::npos) << resolved;
  EXPECT_EQ(resolved.find("msaa_samples"), std::string::npos) << "msaa_samples is not used with FXAA";
  fs::remove_all(out);
}

TEST(MediaCli, InterruptedVideoLeavesNothing) {
  const std::string out = tmp("phd_media_interrupted");
  fs::remove_all(out);
  // A long video (the full 3 s at 60 fps, 640x480), interrupted with SIGINT as soon as its file is being
  // written (polled every 5 ms, at most 60 s): a fixed delay let a fast machine finish the run first.
  const std::string cmd = std::string(PHDLAB_BIN) + " run " + short_rod() + " --out " + out +
                          " --quiet --video --set render.fps=60 --set render.width=640 --set render.height=480" +
                          " > /dev/null 2>&1 & pid=$!; for i in $(seq 12000); do" +
                          " ls '" + out + "'.partial-*/video.mp4* > /dev/null 2>&1 && break;" +
                          " kill -0 $pid 2> /dev/null || break; sleep 0.005; done;" +
                          " kill -INT $pid 2> /dev/null; wait $pid; echo $?";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[64] = {};
  fgets(buf, sizeof buf, p);
  pclose(p);
  const int status = std::atoi(buf);
  if (status == 0) GTEST_SKIP() << "the run finished before the interrupt (machine too fast for this test)";
  EXPECT_EQ(status, 130) << "Ctrl-C exits 128 + SIGINT";
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(fs::path(out).parent_path())) {
    EXPECT_EQ(e.path().string().find(out + "."), std::string::npos) << "left behind: " << e.path();
    EXPECT_EQ(e.path().filename().string().find("video.mp4"), std::string::npos) << e.path();
  }
}

}  // namespace
