// SPDX-License-Identifier: BSD-3-Clause
// The real window under Xvfb (Mesa llvmpipe GLX), driven by scripts (--script) and by real X input
// (xdotool): screenshots not blank, the state JSON, pausing, resizing, divergence, recording, bad input
// and no display. Runs the window over the tests' fake session (phdlab_gui_fake), the same phd_gui code
// as `phdlab gui`.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "render/image.h"

namespace phd::test {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string output;
};

Result shell(const std::string& cmd) {
  Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

// An Xvfb server on a display it picks itself (-displayfd), for the test's lifetime.
class Xvfb {
 public:
  Xvfb() {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      const std::string log = ::testing::TempDir() + "/phdlab_gui_xvfb_" + std::to_string(getpid()) + ".log";
      if (FILE* f = std::fopen(log.c_str(), "w")) dup2(fileno(f), 2);
      const std::string fd = std::to_string(fds[1]);
      execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1600x1000x24", "-nolisten", "tcp", "-noreset",
             static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    // Xvfb writes the number, then "\n" in a second write: read up to the newline before closing the
    // pipe (closing after the number alone kills the server with EPIPE on the newline).
    std::string number;
    char ch = 0;
    while (read(fds[0], &ch, 1) == 1 && ch != '\n') number.push_back(ch);
    close(fds[0]);
    if (!number.empty()) display_ = ":" + number;
    // The number comes as the server starts listening; wait until a client really connects.
    for (int i = 0; i < 100 && !display_.empty(); ++i) {
      if (shell("DISPLAY=" + display_ + " xdotool getdisplaygeometry").status == 0) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    display_.clear();
  }
  ~Xvfb() {
    if (pid_ > 0) kill(pid_, SIGTERM), waitpid(pid_, nullptr, 0);
  }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

class Window : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(x_.display().empty()) << "Xvfb did not start (apt-get install xvfb)";
    dir_ = fs::path(::testing::TempDir()) / ("phdlab_gui_" + std::to_string(getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "config");
  }
  void TearDown() override {
    if (!HasFailure() && !std::getenv("PHDLAB_KEEP_GUI_TEST")) fs::remove_all(dir_);
  }
  // Runs the gui in the test folder with the test's display and config folder.
  std::string env() const {
    return "cd '" + dir_.string() + "' && DISPLAY=" + x_.display() + " XDG_CONFIG_HOME='" + (dir_ / "config").string() + "' ";
  }
  Result gui(const std::string& args) const { return shell(env() + "exec " PHDLAB_GUI_FAKE_BIN " gui " + args + " </dev/null"); }
  Result phdlab_gui(const std::string& args) const { return shell(env() + "exec " PHDLAB_BIN " gui " + args + " </dev/null"); }
  std::string script(const std::string& text) const {
    std::ofstream(dir_ / "script.toml") << text;
    return "script.toml";
  }
  nlohmann::json json(const std::string& name) const {
    std::ifstream f(dir_ / name);
    return nlohmann::json::parse(f);
  }
  // xdotool on the test's display; its output (for failure logs).
  std::string xdotool(const std::string& args) const {
    return shell("DISPLAY=" + x_.display() + " xdotool " + args).output;
  }
  // The window's X id (waits for it to be mapped).
  std::string window_id() const {
    const std::string id = xdotool("search --sync --name 'PHD Lab' | head -1");
    return id.substr(0, id.find('\n'));
  }
  // A left-button drag through the X server from (x0, y0) to (x1, y1) in window pixels, in 10 px moves
  // along x at height y1, then a moment for the release to reach the app. Returns xdotool's output.
  std::string drag(const std::string& wid, int x0, int y0, int x1, int y1) const {
    std::string log = xdotool("windowfocus --sync " + wid + " mousemove --window " + wid + " " + std::to_string(x0) +
                              " " + std::to_string(y0) + " mousedown 1");
    for (int x = x0 + 10; x <= x1; x += 10) {
      log += xdotool("mousemove --window " + wid + " " + std::to_string(x) + " " + std::to_string(y1));
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    log += xdotool("mouseup 1");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    return log;
  }
  static bool wait_for(const fs::path& p, double seconds) {
    for (int i = 0; i < seconds * 20; ++i) {
      if (fs::exists(p)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  void expect_not_blank(const std::string& name, int min_width) const {
    const render::Image img = render::read_png((dir_ / name).string());
    EXPECT_GE(img.width, min_width) << name;
    const render::ImageStats st = render::image_stats(img);
    EXPECT_GT(st.luma_stddev, 8.0) << name;
    EXPECT_GT(st.distinct_colors, 200) << name;
  }

  Xvfb x_;
  fs::path dir_;
};

// A script that writes the state, waits for the test's drag (the file "dragged"), then writes it again.
constexpr const char* kBeforeDragAfter = R"(
[[step]]
frames = 3
[[step]]
state = "before.json"
[[step]]
wait_file = "dragged"
[[step]]
frames = 3
[[step]]
state = "after.json"
[[step]]
quit = true
)";

TEST_F(Window, ScriptedRunScreenshotsStateAndSettingsFolder) {
  const Result r = gui("--script " + script(R"(
[[step]]
set = "controller.pd.b"
value = "500"
[[step]]
set = "controller.phd.beta"
value = "0.2"
[[step]]
ticks = 4000
[[step]]
screenshot = "view.png"
[[step]]
window_screenshot = "window.png"
[[step]]
state = "state.json"
[[step]]
quit = true
)"));
  EXPECT_EQ(r.status, 2) << "a refused step: " << r.output;
  EXPECT_NE(r.output.find("step at line 2: set controller.pd.b = 500 refused: controller.pd.b: expected a number in [0, 100]"),
            std::string::npos)
      << r.output;
  const nlohmann::json s = json("state.json");
  EXPECT_EQ(s["tick"], 4000);
  EXPECT_DOUBLE_EQ(s["time_s"].get<double>(), 4.0);
  EXPECT_EQ(s["paused"], true);
  EXPECT_EQ(s["error"], "");
  // The refused value is named with the table's reason and never applied.
  ASSERT_TRUE(s["refused"].contains("controller.pd.b")) << s.dump();
  EXPECT_NE(s["refused"]["controller.pd.b"].get<std::string>().find("[0, 100]"), std::string::npos);
  ASSERT_EQ(s["cases"].size(), 2u);
  for (const auto& c : s["cases"]) {
    // Resonant sine on a viscous stand-in: eq. 14 on the latest cycle matches the model within 15 %.
    ASSERT_TRUE(c["zeta_live"].is_number()) << c.dump();
    EXPECT_NEAR(c["zeta_live"].get<double>(), c["zeta_model"].get<double>(), 0.15 * c["zeta_model"].get<double>()) << c.dump();
  }
  EXPECT_NEAR(s["cases"][0]["zeta_model"].get<double>(), 0.2 / 3.141592653589793, 1e-12);  // beta took effect
  expect_not_blank("view.png", 300);
  expect_not_blank("window.png", 1000);
  EXPECT_TRUE(fs::exists(dir_ / "config/phdlab/imgui.ini"));
  EXPECT_FALSE(fs::exists(dir_ / "imgui.ini"));  // never the working directory
}

TEST_F(Window, SpacePausesThroughTheXServerAndTheWindowSurvivesAResize) {
  const std::string steps = script(R"(
[[step]]
press = "run_pause"
[[step]]
frames = 20
[[step]]
state = "running.json"
[[step]]
wait_file = "paused_by_x"
[[step]]
frames = 5
[[step]]
state = "paused1.json"
[[step]]
frames = 30
[[step]]
state = "paused2.json"
[[step]]
wait_file = "resized"
[[step]]
frames = 10
[[step]]
window_screenshot = "resized.png"
[[step]]
state = "resized.json"
[[step]]
quit = true
)");
  Result r;
  std::thread app([&] { r = gui("--script " + steps); });
  const bool up = wait_for(dir_ / "running.json", 60);
  std::string log;
  if (up) {
    const std::string wid = window_id();
    log += xdotool("windowfocus --sync " + wid + " mousemove --window " + wid + " 600 300 key space");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::ofstream(dir_ / "paused_by_x") << "";
    ASSERT_TRUE(wait_for(dir_ / "paused2.json", 60));
    log += xdotool("windowsize --sync " + wid + " 1000 640");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::ofstream(dir_ / "resized") << "";
  }
  app.join();
  ASSERT_TRUE(up) << r.output;
  ASSERT_EQ(r.status, 0) << r.output << log;
  const nlohmann::json running = json("running.json"), p1 = json("paused1.json"), p2 = json("paused2.json");
  EXPECT_EQ(running["paused"], false);
  EXPECT_EQ(p1["paused"], true) << log;
  EXPECT_GT(p1["time_s"].get<double>(), 0.0);
  EXPECT_EQ(p1["time_s"], p2["time_s"]);  // paused: simulated time stops
  const nlohmann::json resized = json("resized.json");
  EXPECT_EQ(resized["window"], nlohmann::json::array({1000, 640})) << log;
  expect_not_blank("resized.png", 1000);
}

TEST_F(Window, WindowSizeIsRememberedInImguiIni) {
  const std::string steps = script("[[step]]\nframes = 3\n[[step]]\nstate = \"s.json\"\n[[step]]\nquit = true\n");
  ASSERT_EQ(gui("--width 1000 --height 700 --script " + steps).status, 0);
  EXPECT_EQ(json("s.json")["window"], nlohmann::json::array({1000, 700}));
  ASSERT_EQ(gui("--script " + steps).status, 0);  // the default would be 1280x720
  EXPECT_EQ(json("s.json")["window"], nlohmann::json::array({1000, 700}));
  std::ifstream ini(dir_ / "config/phdlab/imgui.ini");
  const std::string text((std::istreambuf_iterator<char>(ini)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("[Phdlab][Window]\nSize=1000,700"), std::string::npos) << text;
  EXPECT_NE(text.find("[Window][3D view]"), std::string::npos) << text;
}

// A left drag across the 3D view through the X server orbits the camera about its target.
TEST_F(Window, MouseDragOrbitsTheCamera) {
  const std::string steps = script(kBeforeDragAfter);
  Result r;
  std::thread app([&] { r = gui("--script " + steps); });
  const bool up = wait_for(dir_ / "before.json", 60);
  std::string log;
  if (up) {
    // The view is right of the parameter panel, above the plots (default layout, 1280x720).
    log += drag(window_id(), 800, 250, 900, 260);
    std::ofstream(dir_ / "dragged") << "";
  }
  app.join();
  ASSERT_TRUE(up) << r.output;
  ASSERT_EQ(r.status, 0) << r.output << log;
  const nlohmann::json before = json("before.json")["camera"], after = json("after.json")["camera"];
  EXPECT_EQ(before["target_m"], after["target_m"]) << log;  // orbit: about the target
  EXPECT_NE(before["eye_m"], after["eye_m"]) << log;
}

// Ctrl+left drag on the tip of a rod through the X server pulls it (MuJoCo's perturbation): while held,
// that rod has turned toward the mouse, a spring is reported and drawn, the other rods are still; the
// release lets go. The real rod session, unexcited, running at 1x. The first move follows the press
// at once, often within the same frame: the pick must be made where the button went down (ImGui 1.86
// sees only where the mouse is by the frame; picked there, it missed the tip in most runs).
TEST_F(Window, CtrlDragOnTheTipMovesIt) {
  const std::string steps = script(R"(
[[step]]
press = "run_pause"
[[step]]
frames = 20
[[step]]
state = "before.json"
[[step]]
wait_file = "held"
[[step]]
state = "held.json"
[[step]]
wait_file = "released"
[[step]]
frames = 3
[[step]]
state = "after.json"
[[step]]
quit = true
)");
  Result r;
  std::thread app([&] { r = phdlab_gui("rod_chirp --set controller.pd.b=0.5 --set excitation.type='\"none\"' --script " + steps); });
  const bool up = wait_for(dir_ / "before.json", 60);
  std::string log;
  double x0 = 0, y0 = 0;
  if (up) {
    const nlohmann::json tip = json("before.json")["cases"][2]["links_px"]["tip"];  // pd_m0.66kg
    x0 = tip[0].get<double>(), y0 = tip[1].get<double>();
    const std::string wid = window_id();
    auto at = [&](double x, double y) { return std::to_string(int(std::lround(x))) + " " + std::to_string(int(std::lround(y))); };
    // Ctrl first, then the move, then the press, with pauses of a few frames: a person's order; then
    // the drag without a pause.
    log += xdotool("windowfocus --sync " + wid + " mousemove --window " + wid + " " + at(x0, y0) +
                   " sleep 0.3 keydown ctrl sleep 0.3 mousedown 1");
    for (int k = 1; k <= 8; ++k) {
      log += xdotool("mousemove --window " + wid + " " + at(x0, y0 - 10.0 * k));
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the rod follows the spring
    std::ofstream(dir_ / "held") << "";
    wait_for(dir_ / "held.json", 30);
    log += xdotool("mouseup 1 keyup ctrl");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::ofstream(dir_ / "released") << "";
  }
  app.join();
  ASSERT_TRUE(up) << r.output;
  ASSERT_EQ(r.status, 0) << r.output << log;
  const nlohmann::json before = json("before.json"), held = json("held.json"), after = json("after.json");
  EXPECT_EQ(held["perturbing"], "pd_m0.66kg/tip") << held.dump() << log;
  const nlohmann::json& pd = held["cases"][2];
  ASSERT_TRUE(pd.contains("spring")) << pd.dump();
  EXPECT_LT(pd["links_px"]["tip"][1].get<double>(), y0 - 15.0) << "the tip rose on the screen";
  EXPECT_GT(std::abs(pd["values"]["q_rad"].get<double>() - before["cases"][2]["values"]["q_rad"].get<double>()), 0.03);
  EXPECT_NE(pd["values"]["tau_chirp_Nm"].get<double>(), 0.0) << "the pull is recorded as a disturbance";
  for (int c : {0, 1, 3}) EXPECT_LT(std::abs(held["cases"][c]["values"]["q_rad"].get<double>()), 1e-3) << c;
  EXPECT_EQ(after["perturbing"], "");
  EXPECT_FALSE(after["cases"][2].contains("spring"));
  EXPECT_GT(after["time_s"].get<double>(), held["time_s"].get<double>());
}

// A slider dragged through the X server changes the parameter (applied on release): PD's b of the
// fake session, whose model zeta b/(2 sqrt(kJ)) the state reports.
TEST_F(Window, SliderDragChangesTheParameter) {
  const std::string steps = script(kBeforeDragAfter);
  Result r;
  std::thread app([&] { r = gui("--width 1280 --height 720 --script " + steps); });
  const bool up = wait_for(dir_ / "before.json", 60);
  std::string log;
  if (up) {
    // [controller.pd] b's slider: the second row of the first open group (default layout, under the
    // Save and Open rows).
    log += drag(window_id(), 40, 241, 150, 241);
    std::ofstream(dir_ / "dragged") << "";
  }
  app.join();
  ASSERT_TRUE(up) << r.output;
  ASSERT_EQ(r.status, 0) << r.output << log;
  const double before = json("before.json")["cases"][1]["zeta_model"], after = json("after.json")["cases"][1]["zeta_model"];
  EXPECT_NE(before, after) << log;
  EXPECT_GT(after, 0.0);
}

// SIGTERM while recording closes the window as Esc does: the video is finished, a valid MP4.
TEST_F(Window, SigtermWhileRecordingLeavesAValidMp4) {
  fs::create_directories(dir_ / "media");
  const std::string steps = script(R"(
[[step]]
press = "record"
[[step]]
ticks = 600
[[step]]
state = "recording.json"
[[step]]
wait_file = "never"
timeout_s = 60
)");
  Result r;
  std::thread app([&] {
    // exec: $! is the app itself, not a subshell around it.
    r = shell(env() + "exec " PHDLAB_GUI_FAKE_BIN " gui --media-dir media --script " + steps + " </dev/null & echo $! > '" + (dir_ / "pid").string() + "'; wait $!");
  });
  const bool up = wait_for(dir_ / "recording.json", 60);
  const auto killed = std::chrono::steady_clock::now();
  if (up) {
    std::ifstream f(dir_ / "pid");
    int pid = 0;
    f >> pid;
    EXPECT_GT(pid, 0);
    if (pid > 0) kill(pid, SIGTERM);
  }
  app.join();
  ASSERT_TRUE(up) << r.output;
  // Closed by the signal, not by the script's 60 s wait running out.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count(), 20.0);
  EXPECT_EQ(json("recording.json")["recording"], true);
  int videos = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "media")) {
    EXPECT_EQ(e.path().extension(), ".mp4") << e.path();
    std::ifstream v(e.path(), std::ios::binary);
    char head[8] = {};
    v.read(head, 8);
    EXPECT_EQ(std::string(head + 4, 4), "ftyp");
    EXPECT_GT(fs::file_size(e.path()), 1000u);
    ++videos;
  }
  EXPECT_EQ(videos, 1);
}

TEST_F(Window, DivergenceIsShownPausesAndResetRecovers) {
  const Result r = gui("--script " + script(R"(
[[step]]
set = "controller.pd.k"
value = "1e9"
[[step]]
ticks = 200
[[step]]
state = "diverged.json"
[[step]]
window_screenshot = "diverged.png"
[[step]]
press = "run_pause"
[[step]]
frames = 5
[[step]]
state = "still.json"
[[step]]
set = "controller.pd.k"
value = "20"
[[step]]
press = "reset"
[[step]]
ticks = 100
[[step]]
state = "reset.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json d = json("diverged.json"), still = json("still.json"), after = json("reset.json");
  const std::string e = d["error"];
  EXPECT_NE(e.find("joint"), std::string::npos) << e;
  EXPECT_NE(e.find("pd_m0.66kg"), std::string::npos) << e;
  EXPECT_EQ(d["paused"], true);
  EXPECT_LT(d["tick"].get<int>(), 200);
  EXPECT_EQ(still["tick"], d["tick"]);  // run is refused until reset
  EXPECT_EQ(after["error"], "");
  EXPECT_EQ(after["tick"], 100);
  expect_not_blank("diverged.png", 1000);
}

TEST_F(Window, RecordingWritesAnMp4AtSimulationTimeAndQuittingFinishesIt) {
  fs::create_directories(dir_ / "media");
  const Result r = gui("--media-dir media --script " + script(R"(
[[step]]
press = "record"
[[step]]
ticks = 1000
[[step]]
press = "record"
[[step]]
press = "record"
[[step]]
ticks = 500
[[step]]
state = "s.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(json("s.json")["recording"], true);
  int videos = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "media")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(e.path().extension(), ".mp4") << name;  // no partial file left behind
    std::ifstream f(e.path(), std::ios::binary);
    char head[8] = {};
    f.read(head, 8);
    EXPECT_EQ(std::string(head + 4, 4), "ftyp") << name;
    ++videos;
  }
  EXPECT_EQ(videos, 2);  // the stopped one and the one finished by quitting
}

TEST_F(Window, BadInputAndNoDisplayAreOneLineExit2) {
  struct Case {
    std::string args, env, words;
  };
  const Case cases[] = {
      {"missing.toml", "", "missing.toml"},
      {"--set controller.pd.b=500", "", "[0, 100]"},
      {"--script nope.toml", "", "nope.toml"},
      {"--benchmark -1", "", "--benchmark"},
      {"--media-dir nowhere", "", "nowhere"},
      {"", "env -u DISPLAY -u WAYLAND_DISPLAY ", "xvfb-run"},
  };
  for (const Case& c : cases) {
    const Result r = shell("cd '" + dir_.string() + "' && " + c.env + "XDG_CONFIG_HOME='" + (dir_ / "config").string() +
                           "' " + (c.env.empty() ? "DISPLAY=" + x_.display() + " " : "") + PHDLAB_GUI_FAKE_BIN " gui " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.words), std::string::npos) << c.args << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "config/phdlab/imgui.ini"));  // no window was opened
}

// `phdlab gui rod_chirp` itself: the real rod session (four cases), a refused typed value (exit status 2), 45 s of the
// chirp. PHD's live eq. 14 damping at the light tip mass is beta/pi within 15 %, and PD's falls as the
// inertia grows (the paper's point, live).
TEST_F(Window, PhdlabGuiRodChirpLive) {
  const Result r = phdlab_gui("rod_chirp --script " + script(R"(
[[step]]
set = "controller.phd.beta"
value = "2"
[[step]]
ticks = 45000
[[step]]
screenshot = "view.png"
[[step]]
window_screenshot = "window.png"
[[step]]
state = "state.json"
[[step]]
quit = true
)"));
  // The refused step is reported and the script goes on; the exit status says a step was refused.
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("gui script: step at line 2: set controller.phd.beta = 2 refused:"), std::string::npos)
      << r.output;
  const nlohmann::json s = json("state.json");
  EXPECT_EQ(s["kind"], "rod");
  EXPECT_EQ(s["tick"], 45000);
  ASSERT_TRUE(s["refused"].contains("controller.phd.beta")) << s.dump();
  EXPECT_NE(s["refused"]["controller.phd.beta"].get<std::string>().find("[0, 1)"), std::string::npos);
  ASSERT_EQ(s["cases"].size(), 4u);
  std::map<std::string, nlohmann::json> cases;
  for (const auto& c : s["cases"]) cases[c["name"]] = c;
  ASSERT_TRUE(cases.count("phd_m0.66kg") && cases.count("pd_m0.66kg") && cases.count("pd_m4.56kg")) << s.dump();
  const auto& phd = cases["phd_m0.66kg"];
  ASSERT_TRUE(phd["zeta_live"].is_number()) << phd.dump();
  EXPECT_NEAR(phd["zeta_live"].get<double>(), 0.3 / 3.141592653589793, 0.15 * 0.3 / 3.141592653589793);
  ASSERT_TRUE(cases["pd_m4.56kg"]["zeta_live"].is_number() && cases["pd_m0.66kg"]["zeta_live"].is_number());
  EXPECT_LT(cases["pd_m4.56kg"]["zeta_live"].get<double>(), 0.7 * cases["pd_m0.66kg"]["zeta_live"].get<double>());
  expect_not_blank("view.png", 300);
  expect_not_blank("window.png", 1000);
}

// The issue's acceptance test: every rod at 4.56 kg (the live tip-mass input, state kept), then 30 s
// of a sine torque at the heavy rod's natural frequency sqrt(k/J) / (2 pi) = 0.658 Hz. The live eq. 14
// damping is the model's within 15 %: PHD's beta/pi, and PD's b/(2 sqrt(kJ)) with the b matched at
// 0.66 kg, so PD's falls with the inertia while PHD's stays put.
TEST_F(Window, PhdlabGuiSineAtTheNaturalFrequencyMatchesTheModels) {
  const Result r = phdlab_gui("rod_chirp --script " + script(R"(
[[step]]
ticks = 1
[[step]]
input = "tip_mass"
args = { tip_mass_kg = 4.56 }
[[step]]
input = "sine"
args = { f_hz = 600.0, amplitude_Nm = 0.3 }
[[step]]
state = "refused.json"
[[step]]
input = "sine"
args = { f_hz = 0.658, amplitude_Nm = 0.3 }
[[step]]
ticks = 30000
[[step]]
state = "state.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(json("refused.json")["message"].get<std::string>().find("input 'sine'"), std::string::npos);
  const nlohmann::json s = json("state.json");
  EXPECT_EQ(s["tick"], 30001);
  ASSERT_EQ(s["cases"].size(), 4u);
  for (const auto& c : s["cases"]) {
    EXPECT_EQ(c["parameters"]["tip_mass_kg"], 4.56) << c.dump();
    ASSERT_TRUE(c["zeta_live"].is_number() && c["zeta_model"].is_number()) << c.dump();
    const double model = c["zeta_model"].get<double>();
    EXPECT_NEAR(c["zeta_live"].get<double>(), model, 0.15 * model) << c.dump();
    const double J = c["parameters"]["J_kgm2"].get<double>(), k = c["parameters"]["k_Nm_per_rad"].get<double>();
    if (c["law"] == "pd") {
      EXPECT_EQ(c["zeta_model_text"], "b/(2 sqrt(kJ))");
      EXPECT_NEAR(model, c["parameters"]["b_Nms_per_rad"].get<double>() / (2.0 * std::sqrt(k * J)), 1e-12);
      EXPECT_LT(model, 0.5 * 0.3 / 3.141592653589793) << "PD's damping fell with the inertia";
    } else {
      EXPECT_EQ(c["zeta_model_text"], "beta/pi");
      EXPECT_NEAR(model, 0.3 / 3.141592653589793, 1e-12);
    }
  }
}

// "Match PD to PHD" while running: PD's b by the b = "match" rule (identified then: rod_chirp's own
// figure, 0.365 N m s/rad), then PHD's k by eq. 26 from PD's k and PHD's beta; an unknown controller is
// refused in the status line.
TEST_F(Window, MatchButtonsTunePdsDampingAndPhdsStiffness) {
  const Result r = phdlab_gui("rod_chirp --set controller.pd.b=0.5 --script " + script(R"(
[[step]]
ticks = 100
[[step]]
match = "pd"
[[step]]
state = "b.json"
[[step]]
match = "phd"
[[step]]
state = "k.json"
[[step]]
match = "nope"
[[step]]
state = "nope.json"
[[step]]
ticks = 10
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json b = json("b.json"), k = json("k.json");
  for (const auto& c : b["cases"]) {
    if (c["law"] == "pd") {
      EXPECT_NEAR(c["parameters"]["b_Nms_per_rad"].get<double>(), 0.365, 0.002) << c.dump();
    } else {
      EXPECT_EQ(c["parameters"]["k_Nm_per_rad"], 20.0) << c.dump();
    }
  }
  for (const auto& c : k["cases"]) {
    if (c["law"] == "phd") {
      EXPECT_NEAR(c["parameters"]["k_Nm_per_rad"].get<double>(), 20.0 / 0.7, 1e-9) << c.dump();
    }
  }
  EXPECT_NE(json("nope.json")["message"].get<std::string>().find("match nope: not a PD or PHD controller"), std::string::npos);
  EXPECT_EQ(json("nope.json")["error"], "");
}

// DRACO's panels: the controller and the torso payload of a case set live, a sine push through the COM and the Fig. 7
// hip-pitch impulse as inputs; the plots show the hip pitch's q, tau_LL and its loop over q_des - q.
TEST_F(Window, PhdlabGuiDracoPayloadPushesAndTheHipPitchLoop) {
  const Result r = phdlab_gui("draco_stand --script " + script(R"(
[[step]]
ticks = 200
[[step]]
input = "payload"
args = { payload_kg = 10.0 }
case = 1
[[step]]
input = "controller"
args = { controller = 1 }
case = 0
[[step]]
input = "sine_push"
args = { amplitude_N = 60.0, f_hz = 2.0 }
[[step]]
ticks = 1200
[[step]]
input = "hip_impulse"
[[step]]
ticks = 10
[[step]]
window_screenshot = "window.png"
[[step]]
state = "state.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json s = json("state.json");
  EXPECT_EQ(s["kind"], "draco");
  EXPECT_EQ(s["error"], "");
  EXPECT_EQ(s["loop_joint"], "l_hip_pitch");
  ASSERT_EQ(s["cases"].size(), 3u);
  for (int c = 0; c < 3; ++c) {
    const auto& k = s["cases"][c];
    EXPECT_EQ(k["parameters"]["payload_kg"], c == 1 ? 10.0 : 0.0) << k.dump();
    EXPECT_EQ(k["parameters"]["controller"], c == 0 ? 1.0 : double(c)) << "case 0 switched to the second controller";
    EXPECT_NEAR(k["values"]["torso_pitch_ref_rad"].get<double>(), 0.1, 1e-12) << "inside the impulse";
    EXPECT_NE(k["values"]["push_force_z_N"].get<double>(), 0.0);
    EXPECT_EQ(k["values"]["fell"], 0.0);
    EXPECT_GT(k["cycles"].get<int>(), 0) << "loops of the hip pitch under the sine push";
  }
  expect_not_blank("window.png", 1000);
}

// "Identify" on a worker thread: the window keeps drawing frames and the live run goes on while the
// batch path identifies the current parameters (the live beta 0.25, not the file's 0.3; the live 6 kg tip
// mass of both 4.56 kg cases); then the Bode
// plot and the eq. 13 fits, PHD's zeta beta/pi within 15 %.
TEST_F(Window, IdentifyRunsOnAWorkerThreadAndShowsTheFit) {
  const Result r = phdlab_gui("rod_chirp --set sim.duration_s=20 --script " + script(R"(
[[step]]
set = "controller.phd.beta"
value = "0.25"
[[step]]
input = "tip_mass"
args = { tip_mass_kg = 6.0 }
case = 1
[[step]]
input = "tip_mass"
args = { tip_mass_kg = 6.0 }
case = 3
[[step]]
press = "run_pause"
[[step]]
press = "identify"
[[step]]
state = "during.json"
[[step]]
wait = "identify"
timeout_s = 60
[[step]]
frames = 3
[[step]]
window_screenshot = "window.png"
[[step]]
state = "after.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json during = json("during.json"), after = json("after.json");
  ASSERT_TRUE(after.contains("identify")) << after.dump();
  const nlohmann::json& id = after["identify"];
  EXPECT_EQ(id["finished"], true);
  EXPECT_EQ(id["error"], "");
  ASSERT_EQ(id["cases"].size(), 4u) << id.dump();
  EXPECT_EQ(id["cases"][0]["name"], "phd_m0.66kg");
  EXPECT_EQ(id["cases"][1]["name"], "phd_m6.00kg") << "the live tip masses, as Save as experiment keeps them";
  EXPECT_NEAR(id["cases"][0]["zeta"].get<double>(), 0.25 / 3.141592653589793, 0.15 * 0.25 / 3.141592653589793);
  EXPECT_GT(after["frames"].get<long>(), during["frames"].get<long>() + 2) << "frames drawn while it ran";
  EXPECT_GT(after["time_s"].get<double>(), during["time_s"].get<double>()) << "the live run went on";
  expect_not_blank("window.png", 1000);
}

// One renderer, two front ends: the window's view at t = 2 s under the experiment's camera equals
// `phdlab snapshot --time 2` except for the snapshot's captions (time, excitation, case labels: about
// 0.5 % of the pixels), and it is not near-equal by accident (a different time differs more).
TEST_F(Window, ScreenshotEqualsSnapshotButItsCaptions) {
  const Result r = phdlab_gui("rod_chirp --script " + script(R"(
[[step]]
ticks = 2000
[[step]]
screenshot = "gui.png"
width = 1280
height = 720
camera = "experiment"
[[step]]
ticks = 1500
[[step]]
screenshot = "gui_later.png"
width = 1280
height = 720
camera = "experiment"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Result snap = shell("cd '" + dir_.string() + "' && " PHDLAB_BIN " snapshot rod_chirp --time 2 --out snap.png");
  ASSERT_EQ(snap.status, 0) << snap.output;
  const render::Image gui_png = render::read_png((dir_ / "gui.png").string());
  const render::Image snap_png = render::read_png((dir_ / "snap.png").string());
  const render::ImageDiff d = render::compare_images(gui_png, snap_png);
  ASSERT_TRUE(d.same_size);
  EXPECT_LT(d.bad_fraction, 0.01) << "psnr " << d.psnr_db;
  const render::ImageDiff later = render::compare_images(render::read_png((dir_ / "gui_later.png").string()), snap_png);
  EXPECT_GT(later.bad_fraction, d.bad_fraction);
}

// "Save as experiment": the saved file runs with `phdlab run` to the same resolved keys; a tip mass
// moved on every case of its mass index is saved, one moved on a single case is named as not saved.
TEST_F(Window, SavedExperimentRunsWithTheSameSettings) {
  const Result r = phdlab_gui("rod_chirp --set sim.duration_s=8 --script " + script(R"(
[[step]]
set = "controller.phd.beta"
value = "0.2"
[[step]]
set = "controller.pd.k"
value = "35"
[[step]]
input = "tip_mass"
args = { tip_mass_kg = 6.0 }
case = 1
[[step]]
save = "half.toml"
[[step]]
state = "half.json"
[[step]]
input = "tip_mass"
args = { tip_mass_kg = 6.0 }
case = 3
[[step]]
save = "mine.toml"
[[step]]
state = "saved.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const Result run = shell("cd '" + dir_.string() + "' && " PHDLAB_BIN " run mine.toml --quiet --no-figures --out o");
  ASSERT_EQ(run.status, 0) << run.output;
  auto read = [&](const fs::path& p) {
    std::ifstream f(dir_ / p);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  };
  // The keys, comment lines aside (the "# Source:" line names the file each was read from).
  auto keys = [](const std::string& text) {
    std::string out, line;
    std::istringstream in(text);
    while (std::getline(in, line))
      if (line.rfind('#', 0) != 0) out += line + "\n";
    return out;
  };
  const std::string saved = keys(read("mine.toml"));
  EXPECT_NE(saved.find("beta = 0.2"), std::string::npos) << saved;
  EXPECT_NE(saved.find("[controller.pd]\nb = \"match\"\nk = 35"), std::string::npos) << saved;
  EXPECT_NE(saved.find("tip_masses_kg = [0.66, 6.0]"), std::string::npos) << saved;
  EXPECT_EQ(keys(read("o/experiment.toml")), saved);
  EXPECT_EQ(json("saved.json")["message"], "saved mine.toml");
  EXPECT_NE(keys(read("half.toml")).find("tip_masses_kg = [0.66, 4.56]"), std::string::npos);
  const std::string half = json("half.json")["message"];
  EXPECT_EQ(half, "saved half.toml; not saved: phd_m4.56kg's tip mass 6 kg (hover: why)");
}

// Another file opened from the window (the Open field and a dropped .toml share this path); a file
// that does not open leaves the running session as it was, with the reason in the status line.
TEST_F(Window, OpensAnotherExperimentAndKeepsTheRunningOneOnBadInput) {
  const Result r = phdlab_gui("rod_chirp --script " + script(R"(
[[step]]
ticks = 100
[[step]]
open = "nope.toml"
[[step]]
state = "bad.json"
[[step]]
open = "rod_step"
[[step]]
ticks = 50
[[step]]
state = "step.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json bad = json("bad.json"), step = json("step.json");
  EXPECT_EQ(bad["experiment"], "rod_chirp");
  EXPECT_EQ(bad["tick"], 100);
  EXPECT_NE(bad["message"].get<std::string>().find("nope.toml"), std::string::npos) << bad["message"];
  EXPECT_EQ(step["experiment"], "rod_step");
  EXPECT_EQ(step["tick"], 50);
}

TEST_F(Window, BenchmarkPrintsFrameRateAndRealTimeFactor) {
  const Result r = gui("--benchmark 1.5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(" fps, real-time factor "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace phd::test
