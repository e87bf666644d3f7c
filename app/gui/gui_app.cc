// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/gui_app.h"

#include <imgui.h>
#include <imgui_internal.h>
#include <imgui_stdlib.h>  // ImGuiSettingsHandler: the window size kept in imgui.ini
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "render/gl_context.h"  // glcorearb.h before GLFW (GLFW_INCLUDE_NONE)
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <optional>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>
#include <thread>
#include <sys/resource.h>

#include "app/gui/case_law.h"
#include "experiments/rod_identify.h"
#include "app/gui/controls.h"
#include "app/gui/input_label.h"
#include "app/gui/live_signals.h"
#include "app/gui/params_panel.h"
#include "app/gui/plots.h"
#include "app/gui/realtime_sync.h"
#include "app/gui/script.h"
#include "app/gui/view_camera.h"
#include "experiments/output.h"
#include "physics/errors.h"
#include "physics/output_file.h"
#include "render/glfw_context.h"
#include "render/font.h"
#include "render/image.h"
#include "render/pick.h"
#include "render/scene_renderer.h"
#include "render/video_writer.h"

namespace phd::gui {

std::string settings_path() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg != nullptr && *xdg == '/') return std::string(xdg) + "/phdlab/imgui.ini";
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home == '/') return std::string(home) + "/.config/phdlab/imgui.ini";
  return "";
}

namespace {

namespace fs = std::filesystem;

// User and system time of the whole process, all threads [s].
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double wall_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

std::string glfw_error_text;
void on_glfw_error(int, const char* text) { glfw_error_text = text ? text : "?"; }

// The window size kept in imgui.ini under [Phdlab][Window].
struct SavedWindow {
  int width = 0, height = 0;
};
SavedWindow saved_window;

void register_window_settings() {
  ImGuiSettingsHandler h;
  h.TypeName = "Phdlab";
  h.TypeHash = ImHashStr("Phdlab");
  h.ReadOpenFn = [](ImGuiContext*, ImGuiSettingsHandler*, const char* name) -> void* {
    return std::string_view(name) == "Window" ? &saved_window : nullptr;
  };
  h.ReadLineFn = [](ImGuiContext*, ImGuiSettingsHandler*, void* entry, const char* line) {
    int w = 0, hh = 0;
    if (std::sscanf(line, "Size=%d,%d", &w, &hh) == 2 && w >= 320 && hh >= 240 && w <= 16384 && hh <= 16384) {
      static_cast<SavedWindow*>(entry)->width = w, static_cast<SavedWindow*>(entry)->height = hh;
    }
  };
  h.WriteAllFn = [](ImGuiContext*, ImGuiSettingsHandler*, ImGuiTextBuffer* buf) {
    if (saved_window.width > 0) buf->appendf("[Phdlab][Window]\nSize=%d,%d\n\n", saved_window.width, saved_window.height);
  };
  ImGui::GetCurrentContext()->SettingsHandlers.push_back(h);
}

// Which channels the plots show: the joint angle, the controller's torque and the desired angle.
struct PlotChannels {
  int q = -1, tau = -1, q_des = -1, disp = -1;  // disp: q_des - q as the controller sees it, when published
};

int find_channel(const std::vector<std::string>& names, std::initializer_list<const char*> wanted) {
  for (const char* w : wanted) {
    const auto it = std::find(names.begin(), names.end(), w);
    if (it != names.end()) return static_cast<int>(it - names.begin());
  }
  return -1;
}

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

// The window, its GL context, ImGui and the renderer, torn down in reverse order.
class Window {
 public:
  Window(int width, int height, const std::string& title, bool vsync) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
      throw InputError("gui: cannot open a window (" + glfw_error_text +
                       "): use `phdlab run` or `phdlab snapshot` for headless output, or run the gui under xvfb-run");
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (window_ == nullptr) {
      glfwTerminate();
      throw InputError("gui: cannot create an OpenGL 3.3 core window (" + glfw_error_text +
                       "): use `phdlab run` or `phdlab snapshot` for headless output, or run under xvfb-run");
    }
    context_ = render::create_glfw_context(window_);
    glfwSwapInterval(vsync ? 1 : 0);
  }
  ~Window() {
    context_.reset();
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  GLFWwindow* get() const { return window_; }
  render::GlContext& context() { return *context_; }

 private:
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<render::GlContext> context_;
};

// An offscreen colour texture the renderer draws the 3D view into; shown by ImGui as an image.
class ViewTarget {
 public:
  explicit ViewTarget(const render::GlApi& gl) : gl_(gl) {}
  ~ViewTarget() { release(); }
  ViewTarget(const ViewTarget&) = delete;
  ViewTarget& operator=(const ViewTarget&) = delete;
  void ensure(int w, int h) {
    if (w == width_ && h == height_ && fbo_ != 0) return;
    release();
    width_ = w, height_ = h;
    gl_.GenTextures(1, &texture_);
    gl_.BindTexture(GL_TEXTURE_2D, texture_);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_.GenFramebuffers(1, &fbo_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
    if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("gui: the 3D view's framebuffer is incomplete");
    }
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  GLuint fbo() const { return fbo_; }
  GLuint texture() const { return texture_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void release() {
    if (fbo_) gl_.DeleteFramebuffers(1, &fbo_);
    if (texture_) gl_.DeleteTextures(1, &texture_);
    fbo_ = texture_ = 0;
  }
  const render::GlApi& gl_;
  GLuint fbo_ = 0, texture_ = 0;
  int width_ = 0, height_ = 0;
};

class GuiApp {
 public:
  GuiApp(const GuiOptions& options, SessionOpener open, std::unique_ptr<exp::Session> session,
         std::vector<ScriptStep> script);
  ~GuiApp();
  int run();

 private:
  // Stages of a frame.
  void handle_shortcuts();
  void advance_physics();
  void build_ui();
  void draw_view();
  // Panels.
  void panel_controls();
  void panel_view();
  void panel_params();
  void panel_inputs();
  bool identify_finished() const { return !ident_ || ident_->finished.load(); }
  // Mouse perturbation (Ctrl+left drag): pick, pull, release.
  void start_perturbation(double x_px, double y_px);
  void drag_perturbation(double x_px, double y_px);
  void end_perturbation();
  void panel_match();
  std::vector<std::pair<std::string, std::string>> match_targets() const;
  // Case c's colour: the run's figures' (render/palette.h), so a case looks the same here and there.
  ImU32 case_color(int c) const {
    const Eigen::Vector4d rgba = session_->case_rgba(c);
    return ImGui::ColorConvertFloat4ToU32(ImVec4(static_cast<float>(rgba.x()), static_cast<float>(rgba.y()),
                                                 static_cast<float>(rgba.z()), static_cast<float>(rgba.w())));
  }
  std::string match(const std::string& controller);  // a "Match" button: "" when applied, else the reason
  void panel_plots();
  void overlay_help();
  void popup_error();
  struct Rect {
    float x, y, w, h;
  };
  struct Layout {
    Rect controls{}, params{}, view{}, plots{};
    ImGuiCond cond = ImGuiCond_FirstUseEver;
  };
  void layout(bool force);
  // Places a panel of the layout; returns its window flags: behind any floating window (help,
  // Identify, the divergence box) always, and without a background of its own while every panel
  // sits where the layout put it (the cleared frame is that background; llvmpipe spent a large part
  // of a frame blending the panels' full-window fill).
  ImGuiWindowFlags place(const Rect& r) const;
  bool panels_tiled() const;
  void nearest_font_atlas();
  // Actions and helpers.
  void act(Action a);
  bool tick_once();                           // false when the session diverged
  void record_tick();
  void refresh_scene();
  void update_damping();
  void refresh_laws();
  // The joint whose q, tau_LL and loop the plots show (sessions with "<joint>_tau_ll_Nm" channels).
  void choose_loop_joint(int j, bool clear_plots);
  // A live input of the session (a button or a script step): "" when applied, else the reason (also
  // put in the status line).
  std::string apply_input(const std::string& name, const std::map<std::string, double>& args, int c);
  void reset_session();
  void screenshot(const std::string& path, int width = 0, int height = 0, bool experiment_camera = false);
  void window_screenshot(const std::string& path);
  void start_or_stop_recording();
  void save_experiment(const std::string& path);
  void adopt_session();
  void open_experiment(const std::string& path);
  void finish_recording();
  nlohmann::json state() const;
  bool run_script_step();                     // false while the current step waits
  std::string media_path(const std::string& ext) const;

  struct KeyPress {
    int key, mods;
  };
  std::vector<KeyPress> keys_;                // pressed since the last frame (GLFW key callback)
  struct MousePress {
    double x_px, y_px;                        // window pixels, where the button went down
    int mods;                                 // GLFW_MOD_* at that moment
  };
  std::optional<MousePress> left_press_;      // the first left press since the last frame (GLFW callback)
  std::optional<std::pair<double, double>> cursor_px_;  // the cursor as of the events read so far [px]
  GuiOptions options_;
  SessionOpener open_;
  std::unique_ptr<exp::Session> session_;
  std::vector<std::string> dropped_;          // .toml files dropped on the window, opened next frame
  std::string open_path_;                     // the Open field
  std::vector<ScriptStep> script_;
  std::size_t script_pos_ = 0;
  std::int64_t script_frames_left_ = -1;
  bool screenshot_pending_ = false;
  double script_wait_start_s_ = -1.0;

  std::unique_ptr<Window> window_;
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::unique_ptr<ViewTarget> view_;
  std::string ini_path_;

  RealtimeSync sync_;
  LiveSignals live_;
  PlotChannels channels_;
  std::vector<std::string> loop_joints_;      // joints with a tau_LL channel (DRACO), else empty
  int loop_joint_ = 0;
  std::vector<CaseLaw> laws_;
  ParamsPanel params_;
  ViewCamera camera_;
  render::Scene scene_;
  bool running_ = false, follow_ = false, help_ = false, quit_ = false;
  bool script_failed_ = false;  // a step refused or timed out: the window's exit status is 2
  std::string error_;                         // the session's SimulationError, while not reset
  double error_time_s_ = 0.0;
  std::string save_path_;                     // "Save as experiment" field
  std::map<std::string, std::map<std::string, double>> input_args_;  // the inputs panel's fields
  int input_case_ = -1;                       // the inputs panel's target: -1 every case
  struct Perturbation {
    exp::LinkPick pick;
    Eigen::Vector3d plane_normal;             // the drag plane: through the picked point, facing the camera
    exp::LinkSpring spring;
  };
  std::optional<Perturbation> perturb_;
  // "Identify": the batch path's chirp identification on a worker thread (experiments/rod_identify.h).
  struct Identification {
    std::thread worker;
    std::atomic<int> done{0}, total{1};
    std::atomic<bool> cancel{false}, finished{false};
    std::vector<exp::RodIdentifiedCase> result;  // written by the worker before `finished`
    std::string error;                           // likewise
    bool cancelled = false;
  };
  std::unique_ptr<Identification> ident_;
  void start_identify();
  void stop_identify();                       // cancels and joins a running worker
  void window_identify();
  static constexpr double kPerturbStiffness_per_s2 = 200.0;  // k of the mouse spring [1/s^2]
  std::array<float, 2> view_origin_{0.0f, 0.0f};  // the 3D view's top-left in the window [px]
  std::map<std::pair<std::string, int>, float> setting_drag_;  // a per-case slider while dragged
  std::string message_;                       // last screenshot / video / refusal, shown in the status line
  std::string save_message_;                  // the message of the latest save, and what it did not save
  std::vector<std::string> not_saved_;        //   (every line, as a tooltip over that message)
  double next_damping_s_ = 0.0;
  int view_w_ = 640, view_h_ = 480;
  int last_display_w_ = 0, last_display_h_ = 0;
  Layout layout_;
  // Frame statistics.
  double fps_ = 0.0, fps_window_start_s_ = 0.0;
  long fps_frames_ = 0, frames_ = 0;
  double stage_s_[5] = {};                    // wall time spent per stage over the run (benchmark)
  static constexpr long kWarmUpFrames = 30;
  double cpu_at_warm_up_s_ = 0.0;             // process_cpu_s() after kWarmUpFrames frames
  long imgui_vertices_ = 0, imgui_indices_ = 0, imgui_draw_calls_ = 0;  // ImGui's draw data, summed over the frames (benchmark)
  // Recording.
  std::unique_ptr<render::VideoWriter> video_;
  std::string video_path_;
  render::Image video_frame_;
  int video_w_ = 0, video_h_ = 0, video_fps_ = 30;
  double video_next_s_ = 0.0;
};


// ---- Set-up and tear-down ----

GuiApp::GuiApp(const GuiOptions& options, SessionOpener open, std::unique_ptr<exp::Session> session,
               std::vector<ScriptStep> script)
    : options_(options), open_(std::move(open)), session_(std::move(session)), script_(std::move(script)),
      live_(session_->num_cases(), session_->dt_s()) {
  // Stage 1: ImGui and its settings file (read before the window, which takes the remembered size).
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  register_window_settings();
  ini_path_ = settings_path();
  io.IniFilename = nullptr;  // never the working directory; saved explicitly below
  if (!ini_path_.empty()) {
    std::error_code ec;
    fs::create_directories(fs::path(ini_path_).parent_path(), ec);
    if (fs::exists(ini_path_, ec)) ImGui::LoadIniSettingsFromDisk(ini_path_.c_str());
    io.IniFilename = ini_path_.c_str();
  }
  const int w = saved_window.width > 0 ? saved_window.width : options_.width;
  const int h = saved_window.height > 0 ? saved_window.height : options_.height;
  // Stage 2: the window, its GL 3.3 core context, the ImGui back ends and the renderer.
  const bool vsync = options_.benchmark_s <= 0.0 && script_.empty();
  window_ = std::make_unique<Window>(w, h, "PHD Lab - " + options_.experiment, vsync);
  // Key presses are queued by our own callback (installed first, so ImGui's chains to it): ImGui 1.86
  // reads key state once per frame, and a press and release within one frame (a quick tap, xdotool)
  // would be lost.
  glfwSetWindowUserPointer(window_->get(), this);
  glfwSetKeyCallback(window_->get(), [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_PRESS || action == GLFW_REPEAT) {
      static_cast<GuiApp*>(glfwGetWindowUserPointer(w))->keys_.push_back({key, mods});
    }
  });
  glfwSetDropCallback(window_->get(), [](GLFWwindow* w, int count, const char** paths) {
    for (int i = 0; i < count; ++i) static_cast<GuiApp*>(glfwGetWindowUserPointer(w))->dropped_.emplace_back(paths[i]);
  });
  // Where and with which modifiers the left button went down, from the events in their order: ImGui
  // 1.86 polls the cursor once per frame, so a press followed by a move within one frame (a quick
  // Ctrl+drag; more likely the slower the frames) would be seen where the mouse had moved to, and
  // the pick made there missed a small link. The press callback is ours first, ImGui's chains to it.
  glfwSetCursorPosCallback(window_->get(), [](GLFWwindow* w, double x, double y) {
    static_cast<GuiApp*>(glfwGetWindowUserPointer(w))->cursor_px_ = {x, y};
  });
  glfwSetMouseButtonCallback(window_->get(), [](GLFWwindow* w, int button, int action, int mods) {
    GuiApp& app = *static_cast<GuiApp*>(glfwGetWindowUserPointer(w));
    if (button != GLFW_MOUSE_BUTTON_LEFT || action != GLFW_PRESS || app.left_press_) return;  // the first since the last frame
    if (!app.cursor_px_) {
      double x = 0.0, y = 0.0;
      glfwGetCursorPos(w, &x, &y);
      app.cursor_px_ = {x, y};
    }
    app.left_press_ = MousePress{app.cursor_px_->first, app.cursor_px_->second, mods};
  });
  glfwSetCursorEnterCallback(window_->get(), [](GLFWwindow* w, int entered) {
    if (!entered) static_cast<GuiApp*>(glfwGetWindowUserPointer(w))->cursor_px_.reset();
  });
  ImGui_ImplGlfw_InitForOpenGL(window_->get(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  // Glyphs baked at 1:1 and snapped to whole pixels, so the atlas can be sampled nearest (run()):
  // llvmpipe's bilinear lookups of it, made for every pixel ImGui draws, fills included, were a large
  // share of a frame. Lines: no anti-aliasing (borders, grids and separators are all horizontal or
  // vertical on pixel centres, where it changes nothing, and each of its fringes cost llvmpipe as much
  // as the line); the plots' curves turn it on for themselves (plots.cc).
  ImFontConfig font;
  font.OversampleH = 1, font.OversampleV = 1, font.PixelSnapH = true;
  if (fs::exists(render::kDefaultFontPath)) io.Fonts->AddFontFromFileTTF(render::kDefaultFontPath, 15.0f, &font);
  ImGui::StyleColorsLight();
  ImGui::GetStyle().AntiAliasedLines = false;
  ImGui::GetStyle().AntiAliasedLinesUseTex = false;  // the atlas's baked lines want bilinear sampling
  renderer_ = std::make_unique<render::SceneRenderer>(window_->context());
  view_ = std::make_unique<ViewTarget>(window_->context().gl());
  if (saved_window.width > 0) glfwGetWindowSize(window_->get(), &last_display_w_, &last_display_h_);  // keep the ini's layout
  if (const GLFWvidmode* mode = glfwGetVideoMode(glfwGetPrimaryMonitor())) sync_.set_refresh_hz(mode->refreshRate);
  // Stage 3: the session's channels, laws and scene.
  adopt_session();
  running_ = script_.empty();  // a script starts paused: only its steps move the simulation
}

// Takes on session_ (at start, or another file opened): channels, laws, panel, plots and camera.
void GuiApp::adopt_session() {
  perturb_.reset();
  stop_identify();
  ident_.reset();
  const auto& names = session_->channels();
  channels_ = PlotChannels{};
  channels_.q = find_channel(names, {"q_rad"});
  channels_.tau = find_channel(names, {"tau_controller_Nm", "tau_impedance_Nm", "tau_applied_Nm", "tau_Nm"});
  channels_.q_des = find_channel(names, {"q_des_rad"});
  channels_.disp = find_channel(names, {"dq_rad"});
  // A session with per-joint low-level torques (DRACO: "<joint>_tau_ll_Nm") plots one joint, chosen in
  // the plots panel: q, tau_LL and the loop tau_LL over q_des - q. The hip pitch first (Fig. 7).
  loop_joints_.clear();
  const std::string suffix = "_tau_ll_Nm";
  for (const std::string& n : names) {
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) {
      loop_joints_.push_back(n.substr(0, n.size() - suffix.size()));
    }
  }
  loop_joint_ = 0;
  for (std::size_t j = 0; j < loop_joints_.size(); ++j) {
    if (loop_joints_[j].find("hip_pitch") != std::string::npos) {
      loop_joint_ = static_cast<int>(j);
      break;
    }
  }
  if (!loop_joints_.empty()) choose_loop_joint(loop_joint_, false);
  if (channels_.q < 0 && !names.empty()) channels_.q = 0;
  if (channels_.tau < 0 && names.size() > 1) channels_.tau = 1;
  live_ = LiveSignals(session_->num_cases(), session_->dt_s());
  params_ = ParamsPanel{};
  params_.refresh(*session_);
  refresh_laws();
  scene_ = session_->scene();
  camera_.reset(scene_.camera);
  error_.clear();
  next_damping_s_ = 0.0;
  sync_.restart();
}

// Another experiment file (the Open field, or a .toml dropped on the window), opened with the same
// seed and no --set overrides; a file that does not open leaves the running one as it was.
void GuiApp::open_experiment(const std::string& path) {
  exp::RunOptions run;
  run.seed = options_.run.seed;
  std::unique_ptr<exp::Session> next;
  try {
    next = open_(path, run);
  } catch (const InputError& e) {
    message_ = e.what();
    return;
  }
  finish_recording();
  session_ = std::move(next);
  options_.experiment = path;
  adopt_session();
  glfwSetWindowTitle(window_->get(), ("PHD Lab - " + path).c_str());
  message_ = "opened " + path;
}

GuiApp::~GuiApp() {
  stop_identify();
  finish_recording();
  view_.reset();
  renderer_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  if (!ini_path_.empty()) ImGui::SaveIniSettingsToDisk(ini_path_.c_str());
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::DestroyContext();
  window_.reset();
}

// ---- The frame loop ----

int GuiApp::run() {
  const double start_s = wall_s();
  const double start_sim_s = session_->time_s();
  fps_window_start_s_ = start_s;
  if (options_.benchmark_s > 0.0) running_ = true;
  while (!quit_) {
    const double frame_start_s = wall_s();
    glfwPollEvents();
    if (glfwWindowShouldClose(window_->get())) break;
    if (exp::interrupt_signal().load() != 0) break;  // SIGINT/SIGTERM/SIGHUP: close as the window would
    if (!script_.empty() && script_pos_ < script_.size()) {
      while (script_pos_ < script_.size() && run_script_step()) ++script_pos_;
      if (script_pos_ >= script_.size() && !quit_) quit_ = true;  // a script ends by quitting
    }
    ImGui_ImplOpenGL3_NewFrame();
    if (frames_ == 0) nearest_font_atlas();  // made by the first NewFrame
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handle_shortcuts();
    if (!dropped_.empty()) {
      const std::string path = dropped_.back();  // the last of several files dropped at once
      dropped_.clear();
      open_experiment(path);
    }
    const double t_physics = wall_s();
    advance_physics();
    const double t_ui = wall_s();
    build_ui();
    ImGui::Render();
    const double t_view = wall_s();
    draw_view();
    const double t_present = wall_s();
    int dw = 0, dh = 0;
    glfwGetFramebufferSize(window_->get(), &dw, &dh);
    const render::GlApi& gl = window_->context().gl();
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.Viewport(0, 0, dw, dh);
    // The panels' background (they draw none while tiled: place(), panels_tiled()).
    const ImVec4 bg = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    gl.ClearColor(bg.x, bg.y, bg.z, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    const ImDrawData* draw_data = ImGui::GetDrawData();
    imgui_vertices_ += draw_data->TotalVtxCount;
    imgui_indices_ += draw_data->TotalIdxCount;
    for (int i = 0; i < draw_data->CmdListsCount; ++i) imgui_draw_calls_ += draw_data->CmdLists[i]->CmdBuffer.Size;
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (screenshot_pending_) {
      window_screenshot(script_[script_pos_].path);  // the frame just drawn, before the swap
      screenshot_pending_ = false;
      ++script_pos_;
    }
    const double t_swap = wall_s();
    glfwSwapBuffers(window_->get());
    stage_s_[0] += t_ui - t_physics, stage_s_[1] += t_view - t_ui, stage_s_[2] += t_present - t_view;
    stage_s_[3] += t_swap - t_present, stage_s_[4] += wall_s() - t_swap;
    // Statistics and pacing.
    ++frames_, ++fps_frames_;
    if (frames_ == kWarmUpFrames) cpu_at_warm_up_s_ = process_cpu_s();
    const double now_s = wall_s();
    if (now_s - fps_window_start_s_ >= 0.5) {
      fps_ = fps_frames_ / (now_s - fps_window_start_s_);
      fps_frames_ = 0, fps_window_start_s_ = now_s;
    }
    if (options_.benchmark_s > 0.0) {
      if (now_s - start_s >= options_.benchmark_s) break;
    } else if (now_s - frame_start_s < 1.0 / 60.0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / 60.0 - (now_s - frame_start_s)));
    }
  }
  glfwGetWindowSize(window_->get(), &saved_window.width, &saved_window.height);
  if (options_.benchmark_s > 0.0) {
    const double elapsed_s = wall_s() - start_s;
    std::printf("benchmark %s: %.1f fps, real-time factor %.3f (requested %s), %ld frames in %.2f s, view %dx%d, %d cases\n",
                options_.experiment.c_str(), frames_ / elapsed_s, (session_->time_s() - start_sim_s) / elapsed_s,
                sync_.speed_text().c_str(), frames_, elapsed_s, view_w_, view_h_, session_->num_cases());
    const double per = 1e3 / static_cast<double>(std::max(1L, frames_));
    std::printf("  per frame: physics %.2f ms, panels %.2f ms, 3D view %.2f ms, ImGui draw %.2f ms, swap %.2f ms\n",
                stage_s_[0] * per, stage_s_[1] * per, stage_s_[2] * per, stage_s_[3] * per, stage_s_[4] * per);
    std::printf("  ImGui per frame: %ld vertices, %ld indices, %ld draw calls\n", imgui_vertices_ / std::max(1L, frames_), imgui_indices_ / std::max(1L, frames_),
                imgui_draw_calls_ / std::max(1L, frames_));
    // CPU time of every thread of the process (llvmpipe's rasterisers included) per frame after the
    // first frames (shader compilation): steadier than the frame rate on a loaded machine.
    if (frames_ > kWarmUpFrames) {
      std::printf("  CPU per frame (all threads, after %ld frames): %.2f ms\n", kWarmUpFrames,
                  1e3 * (process_cpu_s() - cpu_at_warm_up_s_) / static_cast<double>(frames_ - kWarmUpFrames));
    }
  }
  return script_failed_ ? 2 : 0;
}

void GuiApp::handle_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  std::vector<KeyPress> keys;
  keys.swap(keys_);
  if (io.WantTextInput) return;  // typing into a field
  for (const KeyPress& k : keys) {
    const bool ctrl = (k.mods & GLFW_MOD_CONTROL) != 0, shift = (k.mods & GLFW_MOD_SHIFT) != 0;
    switch (k.key) {
      case GLFW_KEY_SPACE: act(Action::kRunPause); break;
      case GLFW_KEY_RIGHT: act(shift ? Action::kStep10 : Action::kStep1); break;
      case GLFW_KEY_BACKSPACE: act(Action::kReset); break;
      case GLFW_KEY_MINUS:
      case GLFW_KEY_KP_SUBTRACT: act(Action::kSlower); break;
      case GLFW_KEY_EQUAL:
      case GLFW_KEY_KP_ADD: act(Action::kFaster); break;
      case GLFW_KEY_P: if (ctrl) act(Action::kScreenshot); break;
      case GLFW_KEY_V: if (ctrl) act(Action::kRecord); break;
      case GLFW_KEY_F: if (!ctrl) act(Action::kFollow); break;
      case GLFW_KEY_HOME: act(Action::kResetCamera); break;
      case GLFW_KEY_F1: act(Action::kHelp); break;
      case GLFW_KEY_I: if (!ctrl) act(Action::kIdentify); break;
      case GLFW_KEY_ESCAPE: act(Action::kQuit); break;
      case GLFW_KEY_Q: if (ctrl) act(Action::kQuit); break;
      default: break;
    }
  }
}

void GuiApp::act(Action a) {
  switch (a) {
    case Action::kRunPause:
      if (!error_.empty()) break;  // a diverged run is reset first
      running_ = !running_;
      sync_.restart();
      break;
    case Action::kStep1:
    case Action::kStep10:
      running_ = false;
      sync_.restart();
      for (int i = 0; i < (a == Action::kStep1 ? 1 : 10) && error_.empty(); ++i) tick_once();
      refresh_scene();
      update_damping();
      break;
    case Action::kReset: reset_session(); break;
    case Action::kSlower: sync_.slower(); break;
    case Action::kFaster: sync_.faster(); break;
    case Action::kScreenshot: screenshot(media_path(".png")); break;
    case Action::kRecord: start_or_stop_recording(); break;
    case Action::kFollow: follow_ = !follow_; break;
    case Action::kResetCamera: camera_.reset(session_->scene().camera); break;
    case Action::kIdentify: start_identify(); break;
    case Action::kHelp: help_ = !help_; break;
    case Action::kQuit: quit_ = true; break;
  }
}

// ---- Physics ----

bool GuiApp::tick_once() {
  if (session_->done()) {
    running_ = false;
    return false;
  }
  try {
    session_->step(1);
  } catch (const SimulationError& e) {
    error_ = e.what();
    error_time_s_ = session_->time_s();
    running_ = false;
    return false;
  }
  record_tick();
  if (video_ && session_->time_s() + 1e-12 >= video_next_s_) {
    // A video frame at simulation time: the scene of this tick, with the view's camera.
    render::Scene frame = session_->scene();
    frame.camera = camera_.camera();
    try {
      renderer_->render(frame, video_w_, video_h_, video_frame_);
      video_->add_frame_swap(video_frame_);
    } catch (const std::exception& e) {
      message_ = std::string("recording stopped: ") + e.what();
      video_.reset();  // the partial file is removed: no broken video
    }
    video_next_s_ += 1.0 / video_fps_;
  }
  return true;
}

void GuiApp::record_tick() {
  const double t = session_->time_s();
  for (int c = 0; c < session_->num_cases(); ++c) {
    const std::span<const double> v = session_->sample(c);
    const double q = channels_.q >= 0 ? v[channels_.q] : NAN;
    const double tau = channels_.tau >= 0 ? v[channels_.tau] : NAN;
    const double q_des = channels_.q_des >= 0 ? v[channels_.q_des] : 0.0;
    live_.record(c, t, q, tau, channels_.disp >= 0 ? v[channels_.disp] : q_des - q);
  }
}

void GuiApp::advance_physics() {
  const double now_s = wall_s();
  if (!running_ || !error_.empty()) {
    sync_.restart();
    return;
  }
  sync_.begin_frame(now_s, session_->time_s());
  bool exhausted = false;
  while (running_ && sync_.want_tick(session_->time_s())) {
    if (wall_s() - now_s >= sync_.budget_s()) {
      exhausted = true;
      break;
    }
    // A few ticks between clock reads: a tick is microseconds, the clock read is not free.
    for (int i = 0; i < 8 && running_ && sync_.want_tick(session_->time_s()); ++i)
      if (!tick_once()) break;
  }
  sync_.end_frame(wall_s(), session_->time_s(), exhausted);
  refresh_scene();
  if (session_->time_s() >= next_damping_s_) update_damping();
}

void GuiApp::refresh_scene() {
  if (!error_.empty()) return;  // the last good scene stays: nothing non-finite is drawn
  scene_ = session_->scene();
}

void GuiApp::update_damping() {
  for (int c = 0; c < session_->num_cases(); ++c) live_.update_damping(c, laws_[c].k_Nm_per_rad);
  next_damping_s_ = session_->time_s() + 0.25;
}

void GuiApp::refresh_laws() {
  laws_.clear();
  for (int c = 0; c < session_->num_cases(); ++c) {
    laws_.push_back(case_law(*session_, params_.resolved_toml(), c));
    if (!loop_joints_.empty()) {
      // eq. 14 with the chosen joint's low-level stiffness; no model line (the joint's inertia varies).
      laws_.back().k_Nm_per_rad = session_->case_parameter(c, "k_Nm_per_rad:" + loop_joints_[loop_joint_]);
    }
  }
}

void GuiApp::choose_loop_joint(int j, bool clear_plots) {
  loop_joint_ = std::clamp(j, 0, static_cast<int>(loop_joints_.size()) - 1);
  const std::string& joint = loop_joints_[loop_joint_];
  const auto& names = session_->channels();
  channels_.q = find_channel(names, {(joint + "_q_rad").c_str()});
  channels_.tau = find_channel(names, {(joint + "_tau_ll_Nm").c_str()});
  channels_.q_des = find_channel(names, {(joint + "_q_des_rad").c_str()});
  channels_.disp = -1;  // q_des - q
  if (clear_plots) {
    live_.clear();
    refresh_laws();
    next_damping_s_ = 0.0;
  }
}

std::string GuiApp::apply_input(const std::string& name, const std::map<std::string, double>& args, int c) {
  try {
    session_->input(name, args, c);
  } catch (const InputError& e) {
    message_ = e.what();
    return message_;
  }
  message_ = "input " + name + (c < 0 ? std::string() : " on " + session_->case_name(c));
  refresh_laws();  // a tip mass changes J, and with it PD's b/(2 sqrt(kJ))
  return "";
}

void GuiApp::reset_session() {
  perturb_.reset();  // the session's reset releases its springs
  finish_recording();
  session_->reset();
  error_.clear();
  live_.clear();
  params_.refresh(*session_);
  refresh_laws();
  scene_ = session_->scene();
  next_damping_s_ = 0.0;
  sync_.restart();
}

// ---- Output: screenshots, video, state ----

std::string GuiApp::media_path(const std::string& ext) const {
  const std::string stem = fs::path(options_.experiment).stem().string();
  return (fs::path(options_.media_dir) / ("phdlab-" + stem + "-" + timestamp() + "-t" +
                                          std::to_string(session_->tick()) + ext)).string();
}

void GuiApp::screenshot(const std::string& path, int width, int height, bool experiment_camera) {
  render::Scene s = scene_;
  if (!experiment_camera) s.camera = camera_.camera();
  try {
    write_png(path, renderer_->render(s, width > 0 ? width : view_w_, height > 0 ? height : view_h_));
    message_ = "screenshot " + path;
  } catch (const InputError& e) {
    message_ = e.what();
  }
}

void GuiApp::window_screenshot(const std::string& path) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_->get(), &w, &h);
  const render::GlApi& gl = window_->context().gl();
  render::Image img(w, h);
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  gl.ReadBuffer(GL_BACK);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  for (int y = 0; y < h / 2; ++y) std::swap_ranges(img.pixel(0, y), img.pixel(0, y) + 4 * w, img.pixel(0, h - 1 - y));
  try {
    write_png(path, img);
    message_ = "window screenshot " + path;
  } catch (const InputError& e) {
    message_ = e.what();
  }
}

// "Save as experiment": the session's resolved file (every key, with the changes made here) with the
// per-case settings (tip mass, payload, controller) folded into its keys where they can say them
// (Session::settings_toml), which `phdlab run` reads back to the same settings. The status line names
// what the keys cannot say: the first such setting and how many more; hovering it gives every reason.
void GuiApp::save_experiment(const std::string& path) {
  try {
    std::vector<std::string> not_saved;
    const std::string text = session_->settings_toml(&not_saved);
    write_file_atomically(path, text, "experiment file");
    message_ = "saved " + path;
    if (!not_saved.empty()) {  // the setting, short enough for the status line; its reason on hover
      const std::string& first = not_saved.front();
      message_ += "; not saved: " + first.substr(0, first.find(": "));
      if (not_saved.size() > 1) message_ += " and " + std::to_string(not_saved.size() - 1) + " more";
      message_ += " (hover: why)";
    }
    save_message_ = message_;
    not_saved_ = std::move(not_saved);
  } catch (const InputError& e) {
    message_ = e.what();
  }
}

void GuiApp::start_or_stop_recording() {
  if (video_) {
    finish_recording();
    return;
  }
  render::VideoSettings vs;
  vs.width = std::max(16, view_w_ & ~1), vs.height = std::max(16, view_h_ & ~1);
  vs.fps = video_fps_;
  video_path_ = media_path(".mp4");
  try {
    video_ = std::make_unique<render::VideoWriter>(video_path_, vs);
  } catch (const std::exception& e) {
    message_ = std::string("cannot record: ") + e.what();
    return;
  }
  video_w_ = vs.width, video_h_ = vs.height;
  video_frame_ = render::Image(video_w_, video_h_);
  video_next_s_ = session_->time_s();
  message_ = "recording " + video_path_;
}

void GuiApp::finish_recording() {
  if (!video_) return;
  try {
    if (video_->frames() > 0) {
      video_->finish();
      message_ = "video " + video_path_ + " (" + std::to_string(video_->frames()) + " frames)";
    } else {
      message_ = "no frames recorded; no video written";
    }
  } catch (const std::exception& e) {
    message_ = std::string("video not written: ") + e.what();
  }
  video_.reset();  // without finish() the writer removes its partial file
}

nlohmann::json GuiApp::state() const {
  nlohmann::json j;
  j["experiment"] = options_.experiment;
  j["kind"] = session_->kind();
  j["time_s"] = session_->time_s();
  j["tick"] = session_->tick();
  j["total_ticks"] = session_->total_ticks();
  j["paused"] = !running_;
  j["speed"] = sync_.speed_text();
  j["measured_speed"] = sync_.measured_speed();
  j["lagging"] = sync_.lagging();
  j["fps"] = fps_;
  j["frames"] = frames_;
  j["recording"] = video_ != nullptr;
  j["follow"] = follow_;
  j["help"] = help_;
  j["error"] = error_;
  j["message"] = message_;
  int ww = 0, wh = 0;
  glfwGetWindowSize(window_->get(), &ww, &wh);
  j["window"] = {ww, wh};
  j["view"] = {view_w_, view_h_};
  const render::Camera cam = camera_.camera();
  j["camera"] = {{"eye_m", {cam.eye_m.x(), cam.eye_m.y(), cam.eye_m.z()}},
                 {"target_m", {cam.target_m.x(), cam.target_m.y(), cam.target_m.z()}}};
  j["refused"] = params_.refused();
  if (ident_) {
    nlohmann::json id;
    id["finished"] = ident_->finished.load();
    id["progress"] = static_cast<double>(ident_->done.load()) / ident_->total.load();
    if (ident_->finished) {
      id["error"] = ident_->error;
      id["cancelled"] = ident_->cancelled;
      for (const exp::RodIdentifiedCase& r : ident_->result) {
        id["cases"].push_back({{"name", r.name}, {"zeta", r.fit.zeta()}, {"f_n_hz", r.fit.natural_frequency_hz()},
                               {"bins", r.frf.f_hz.size()}});
      }
    }
    j["identify"] = id;
  }
  j["loop_joint"] = loop_joints_.empty() ? "" : loop_joints_[loop_joint_];
  j["perturbing"] = perturb_ ? session_->case_name(perturb_->pick.case_index) + "/" + perturb_->pick.link : "";
  for (int c = 0; c < session_->num_cases(); ++c) {
    nlohmann::json k;
    k["name"] = session_->case_name(c);
    nlohmann::json values;
    const std::span<const double> v = session_->sample(c);
    for (std::size_t i = 0; i < v.size(); ++i) values[session_->channels()[i]] = std::isfinite(v[i]) ? nlohmann::json(v[i]) : nlohmann::json();
    k["values"] = values;
    const LiveDamping& d = live_.damping(c);
    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
    k["zeta_live"] = num(d.zeta);
    k["cycle_f_hz"] = num(d.f_hz);
    k["cycles"] = d.cycles;
    k["law"] = laws_[c].law;
    k["zeta_model"] = num(laws_[c].zeta_model);
    k["zeta_model_text"] = laws_[c].model_text;
    for (const auto& [link, origin] : session_->link_origins(c)) {
      const Eigen::Vector3d px = render::project_to_pixel(cam, view_w_, view_h_, origin);
      k["links_px"][link] = {view_origin_[0] + px.x(), view_origin_[1] + px.y()};  // window pixels
    }
    if (const auto sp = session_->link_spring(c)) {
      k["spring"] = {{"point_m", {sp->point_world_m.x(), sp->point_world_m.y(), sp->point_world_m.z()}},
                     {"target_m", {sp->target_world_m.x(), sp->target_world_m.y(), sp->target_world_m.z()}},
                     {"force_N", {sp->force_world_N.x(), sp->force_world_N.y(), sp->force_world_N.z()}}};
    }
    for (const char* p : {"tip_mass_kg", "J_kgm2", "k_Nm_per_rad", "b_Nms_per_rad", "beta", "payload_kg", "controller"}) {
      const double v = session_->case_parameter(c, p);
      if (std::isfinite(v)) k["parameters"][p] = v;
    }
    j["cases"].push_back(k);
  }
  return j;
}

bool GuiApp::run_script_step() {
  const ScriptStep& s = script_[script_pos_];
  switch (s.kind) {
    case ScriptStep::Kind::kSet: {
      const std::string why = params_.apply(*session_, s.key, s.value);
      message_ = why.empty() ? "set " + s.key + " = " + s.value : why;
      if (!why.empty()) {  // the script goes on, as a person's would; the exit status tells
        std::cerr << "phdlab: gui script: step at line " << s.line << ": set " << s.key << " = " << s.value
                  << " refused: " << why << "\n";
        script_failed_ = true;
      }
      refresh_laws();
      return true;
    }
    case ScriptStep::Kind::kInput: apply_input(s.key, s.args, s.case_index); return true;
    case ScriptStep::Kind::kMatch: match(s.key); return true;
    case ScriptStep::Kind::kWaitIdentify: {
      if (script_wait_start_s_ < 0.0) script_wait_start_s_ = wall_s();
      if (identify_finished()) {
        script_wait_start_s_ = -1.0;
        return true;
      }
      if (wall_s() - script_wait_start_s_ > s.timeout_s) {
        std::cerr << "phdlab: gui script: step at line " << s.line << ": identify did not finish within " << s.timeout_s << " s\n";
        script_failed_ = true;
        quit_ = true;
        script_pos_ = script_.size();
      }
      return false;
    }
    case ScriptStep::Kind::kPress: act(s.action); return true;
    case ScriptStep::Kind::kTicks:
      for (std::int64_t i = 0; i < s.count && error_.empty() && tick_once(); ++i) {
        if (session_->time_s() >= next_damping_s_) update_damping();
      }
      refresh_scene();
      update_damping();
      return true;
    case ScriptStep::Kind::kFrames:
      if (script_frames_left_ < 0) script_frames_left_ = s.count;
      if (script_frames_left_-- > 0) return false;
      script_frames_left_ = -1;
      return true;
    case ScriptStep::Kind::kWaitFile: {
      if (script_wait_start_s_ < 0.0) script_wait_start_s_ = wall_s();
      std::error_code ec;
      if (fs::exists(s.path, ec)) {
        script_wait_start_s_ = -1.0;
        return true;
      }
      if (wall_s() - script_wait_start_s_ > s.timeout_s) {
        std::cerr << "phdlab: gui script: step at line " << s.line << ": " << s.path << " did not appear within "
                  << s.timeout_s << " s\n";
        script_failed_ = true;
        quit_ = true;
        script_pos_ = script_.size();
      }
      return false;
    }
    case ScriptStep::Kind::kScreenshot:
    case ScriptStep::Kind::kWindowScreenshot:
      // Two frames first: ImGui sizes a window that appears (the divergence box) on its first frame and
      // shows it on the next; the view takes the window's size. A screenshot shows a settled window.
      if (script_frames_left_ < 0) script_frames_left_ = 2;
      if (script_frames_left_-- > 0) return false;
      script_frames_left_ = -1;
      if (s.kind == ScriptStep::Kind::kWindowScreenshot) {
        screenshot_pending_ = true;  // taken after this frame is drawn (run())
        return false;
      }
      screenshot(s.path, s.width, s.height, s.experiment_camera);
      return true;
    case ScriptStep::Kind::kState:
      write_file_atomically(s.path, state().dump(2) + "\n", "gui state");
      return true;
    case ScriptStep::Kind::kSave: save_experiment(s.path); return true;
    case ScriptStep::Kind::kOpen: open_experiment(s.path); return true;
    case ScriptStep::Kind::kQuit: quit_ = true; return true;
  }
  return true;
}

// ---- Drawing ----

void GuiApp::draw_view() {
  view_->ensure(view_w_, view_h_);
  if (follow_) {
    const Eigen::AlignedBox3d box = render::scene_bounds(scene_);
    if (!box.isEmpty()) camera_.follow(box.center());
  }
  render::Scene s = scene_;
  s.camera = camera_.camera();
  renderer_->draw(s, view_w_, view_h_, view_->fbo());
}

void GuiApp::build_ui() {
  const ImGuiIO& io = ImGui::GetIO();
  const int dw = static_cast<int>(io.DisplaySize.x), dh = static_cast<int>(io.DisplaySize.y);
  layout(dw != last_display_w_ || dh != last_display_h_);
  last_display_w_ = dw, last_display_h_ = dh;
  panel_controls();
  panel_params();
  panel_view();
  panel_plots();
  if (help_) overlay_help();
  if (ident_) window_identify();
  popup_error();
}


// Panels: controls across the top, parameters on the left, the 3D view and the plots on the right.
// Placed on first use and whenever the window's size changes; moved or resized by hand otherwise
// (imgui.ini keeps that).
void GuiApp::layout(bool force) {
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  const ImGuiCond cond = force ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
  // Whole pixels, as ImGui places windows (panels_tiled() compares them).
  const float top = 58.0f, left = std::floor(std::min(390.0f, d.x * 0.32f)), view_h = std::floor((d.y - top) * 0.56f);
  layout_.controls = {0, 0, d.x, top};
  layout_.params = {0, top, left, d.y - top};
  layout_.view = {left, top, d.x - left, view_h};
  layout_.plots = {left, top + view_h, d.x - left, d.y - top - view_h};
  layout_.cond = cond;
}

ImGuiWindowFlags GuiApp::place(const Rect& r) const {
  ImGui::SetNextWindowPos(ImVec2(r.x, r.y), layout_.cond);
  ImGui::SetNextWindowSize(ImVec2(std::max(r.w, 50.0f), std::max(r.h, 50.0f)), layout_.cond);
  return ImGuiWindowFlags_NoBringToFrontOnFocus | (panels_tiled() ? ImGuiWindowFlags_NoBackground : 0);
}

// Whether the four panels stood at their layout rectangles on the last frame (none moved, resized or
// collapsed by hand), so that none overlaps another.
bool GuiApp::panels_tiled() const {
  const std::pair<const char*, const Rect*> panels[] = {
      {"Controls", &layout_.controls}, {"Parameters", &layout_.params}, {"3D view", &layout_.view}, {"Plots", &layout_.plots}};
  for (const auto& [name, r] : panels) {
    const ImGuiWindow* w = ImGui::FindWindowByName(name);
    if (w == nullptr || w->Collapsed || std::abs(w->Pos.x - r->x) > 1.0f || std::abs(w->Pos.y - r->y) > 1.0f ||
        std::abs(w->Size.x - std::max(r->w, 50.0f)) > 1.0f || std::abs(w->Size.y - std::max(r->h, 50.0f)) > 1.0f) {
      return false;
    }
  }
  return true;
}

// The font atlas sampled nearest: its glyphs are baked at 1:1 and drawn on whole pixels (the font's
// configuration), so this changes no text; fills sample its one white texel either way.
void GuiApp::nearest_font_atlas() {
  const render::GlApi& gl = window_->context().gl();
  GLint bound = 0;
  gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &bound);
  gl.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(reinterpret_cast<std::intptr_t>(ImGui::GetIO().Fonts->TexID)));
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(bound));
}

void GuiApp::panel_controls() {
  const ImGuiWindowFlags tiled = place(layout_.controls);
  ImGui::Begin("Controls", nullptr, tiled | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoScrollbar);
  // Row 1: the buttons, each with its shortcut in its tooltip.
  auto button = [&](const char* label, Action a) {
    if (ImGui::Button(label)) act(a);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (%s)", std::string(control(a).what).c_str(), std::string(control(a).shortcut).c_str());
    ImGui::SameLine();
  };
  button(running_ ? "Pause" : "Run", Action::kRunPause);
  button("Step", Action::kStep1);
  button("Step 10", Action::kStep10);
  button("Reset", Action::kReset);
  button("-", Action::kSlower);
  ImGui::Text("%s", sync_.speed_text().c_str());
  ImGui::SameLine();
  button("+", Action::kFaster);
  button("Screenshot", Action::kScreenshot);
  button(video_ ? "Stop recording" : "Record", Action::kRecord);
  bool follow = follow_;
  if (ImGui::Checkbox("Follow", &follow)) act(Action::kFollow);
  ImGui::SameLine();
  button(ident_ && !ident_->finished ? "Identifying..." : "Identify", Action::kIdentify);
  button("Help (F1)", Action::kHelp);
  ImGui::NewLine();
  // Row 2: time, speeds, frame rate, and what just happened.
  const double measured = sync_.measured_speed();
  ImGui::Text("t = %.3f s / %.1f s   tick %lld   speed %s", session_->time_s(), session_->total_ticks() * session_->dt_s(),
              static_cast<long long>(session_->tick()), sync_.speed_text().c_str());
  ImGui::SameLine();
  if (running_ && measured > 0.0) ImGui::Text("  measured %.3gx", measured);
  else ImGui::TextDisabled("  %s", running_ ? "measuring" : (session_->done() ? "finished" : "paused"));
  ImGui::SameLine();
  ImGui::Text("  %.0f fps", fps_);
  if (running_ && sync_.lagging()) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.8f, 0.2f, 0.0f, 1.0f), "  physics cannot keep up with %s", sync_.speed_text().c_str());
  }
  if (!message_.empty()) {
    ImGui::SameLine();
    ImGui::TextDisabled("  %s", message_.c_str());
    if (message_ == save_message_ && !not_saved_.empty() && ImGui::IsItemHovered()) {
      ImGui::BeginTooltip();
      ImGui::TextUnformatted("not saved (the file's keys cannot say these):");
      for (const std::string& line : not_saved_) ImGui::BulletText("%s", line.c_str());
      ImGui::EndTooltip();
    }
  }
  ImGui::End();
}

void GuiApp::panel_params() {
  const ImGuiWindowFlags tiled = place(layout_.params);
  ImGui::Begin("Parameters", nullptr, tiled);
  ImGui::TextDisabled("%s: %d cases, dt %.4g s", session_->kind().c_str(), session_->num_cases(), session_->dt_s());
  if (save_path_.empty()) {
    save_path_ = (fs::path(options_.media_dir) / (fs::path(options_.experiment).stem().string() + "-saved.toml")).string();
  }
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  ImGui::InputText("##save", &save_path_);
  ImGui::SameLine();
  if (ImGui::Button("Save as experiment")) save_experiment(save_path_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("the current settings as a file `phdlab run` accepts");
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  const bool enter = ImGui::InputTextWithHint("##open", "experiment name or .toml path", &open_path_,
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !open_path_.empty()) open_experiment(open_path_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("open another experiment (or drop a .toml on the window)");
  panel_inputs();
  if (params_.draw(*session_)) refresh_laws();
  ImGui::End();
}

// The session's live inputs: per-case settings (the tip mass) as sliders, one per case, applied on
// release; events (impulse, step, chirp, sine, stop) as buttons with their arguments' fields, on every
// case or the one chosen.
void GuiApp::panel_inputs() {
  const std::span<const exp::InputSpec> inputs = session_->inputs();
  if (inputs.empty()) return;
  if (!ImGui::CollapsingHeader("Excitation and inputs", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const int n = session_->num_cases();
  for (const exp::InputSpec& in : inputs) {
    if (!in.per_case_setting || in.args.empty()) continue;
    const exp::InputArg& a = in.args.front();
    for (int c = 0; c < n; ++c) {
      const auto id = std::make_pair(in.name, c);
      const double now = session_->case_parameter(c, a.name);
      float v = setting_drag_.count(id) ? setting_drag_[id] : static_cast<float>(std::isfinite(now) ? now : a.def);
      const std::string label = "##" + in.name + std::to_string(c);
      ImGui::PushStyleColor(ImGuiCol_Text, case_color(c));
      ImGui::TextUnformatted(session_->case_name(c).c_str());
      ImGui::PopStyleColor();
      ImGui::SameLine(ImGui::GetContentRegionAvail().x * 0.42f);
      ImGui::SetNextItemWidth(-1.0f);
      if (!in.choices.empty()) {  // a choice (DRACO's controller per case): a list, applied on selection
        const int now_i = std::isfinite(now) ? static_cast<int>(now) : 0;
        const char* shown = now_i >= 0 && now_i < static_cast<int>(in.choices.size()) ? in.choices[now_i].c_str() : "?";
        if (ImGui::BeginCombo(label.c_str(), shown)) {
          for (std::size_t k = 0; k < in.choices.size(); ++k) {
            if (ImGui::Selectable(in.choices[k].c_str(), static_cast<int>(k) == now_i)) {
              apply_input(in.name, {{a.name, static_cast<double>(k)}}, c);
            }
          }
          ImGui::EndCombo();
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", in.description.c_str());
        continue;
      }
      const bool log = a.min > 0.0 && a.max / a.min >= 50.0;
      if (ImGui::SliderFloat(label.c_str(), &v, static_cast<float>(a.min), static_cast<float>(a.max),
                             (input_arg_label(a) + " %.3g").c_str(), log ? ImGuiSliderFlags_Logarithmic : 0)) {
        setting_drag_[id] = v;
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s: %s", in.description.c_str(), a.description.c_str());
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        apply_input(in.name, {{a.name, static_cast<double>(v)}}, c);
        setting_drag_.erase(id);
      }
    }
  }
  // The events' target.
  const std::string target = input_case_ < 0 ? std::string("every case") : session_->case_name(input_case_);
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  if (ImGui::BeginCombo("on##inputcase", target.c_str())) {
    if (ImGui::Selectable("every case", input_case_ < 0)) input_case_ = -1;
    for (int c = 0; c < n; ++c)
      if (ImGui::Selectable(session_->case_name(c).c_str(), input_case_ == c)) input_case_ = c;
    ImGui::EndCombo();
  }
  if (input_case_ >= n) input_case_ = -1;
  // The events' buttons, as wide as the widest name.
  float button_w = 0.0f;
  for (const exp::InputSpec& in : inputs) {
    if (!in.per_case_setting) button_w = std::max(button_w, ImGui::CalcTextSize(in.name.c_str()).x);
  }
  button_w += 2.0f * ImGui::GetStyle().FramePadding.x;
  for (const exp::InputSpec& in : inputs) {
    if (in.per_case_setting) continue;
    ImGui::PushID(in.name.c_str());
    std::map<std::string, double>& args = input_args_[in.name];
    for (const exp::InputArg& a : in.args) args.emplace(a.name, a.def);
    const float em = ImGui::GetFontSize(), gap = ImGui::GetStyle().ItemSpacing.x;
    if (ImGui::Button(in.name.c_str(), ImVec2(button_w, 0.0f))) apply_input(in.name, args, input_case_);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", in.description.c_str());
    // Each field after its name and unit, "f0 [Hz] [0.05]", flowing onto more rows (indented past the
    // button) when the next does not fit.
    const float row_x = ImGui::GetCursorPosX();  // the row's start (the button's line is done)
    const float indent = row_x + button_w + gap, right = row_x + ImGui::GetContentRegionAvail().x;
    const float field_w = 3.8f * em;
    float x = indent;
    for (const exp::InputArg& a : in.args) {
      const std::string label = input_arg_label(a);
      const float inner = ImGui::GetStyle().ItemInnerSpacing.x;  // between a name and its field
      const float need = ImGui::CalcTextSize(label.c_str()).x + inner + field_w;
      if (x > indent && x + need > right) x = indent;  // a new row
      else ImGui::SameLine();
      ImGui::SetCursorPosX(x);
      ImGui::AlignTextToFramePadding();
      ImGui::TextDisabled("%s", label.c_str());
      ImGui::SameLine(0.0f, inner);
      ImGui::SetNextItemWidth(field_w);
      double& v = args[a.name];
      ImGui::InputDouble(("##" + a.name).c_str(), &v, 0.0, 0.0, "%.4g");
      if (ImGui::IsItemDeactivatedAfterEdit()) v = std::clamp(v, a.min, a.max);
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s: %s, in [%g, %g]", a.name.c_str(), a.description.c_str(), a.min, a.max);
      x += need + gap;
    }
    ImGui::PopID();
  }
  panel_match();
  ImGui::Separator();
}

// "Match PD to PHD": PD's b by the b = "match" rule (its FRF synced to match_to's at the first tip mass,
// identified now) and PHD's stiffness by eq. 26, k = k_PD / (1 - beta) with the PD of its matched_to,
// through the file's own keys, so a saved experiment keeps them.
void GuiApp::panel_match() {
  bool first = true;
  for (const auto& [controller, law] : match_targets()) {
    if (!first) ImGui::SameLine();
    first = false;
    const bool pd = law == "pd";
    const std::string label = "Match " + controller + (pd ? " b to PHD" : " k to PD (eq. 26)");
    if (ImGui::Button(label.c_str())) match(controller);
    if (ImGui::IsItemHovered()) {
      ImGui::SetTooltip("%s", pd ? "b = \"match\": PD's FRF magnitude synced to its match_to controller at the first "
                                   "tip mass (identified now)"
                                 : "k = k_PD / (1 - beta), eq. 26, with the PD controller named by matched_to");
    }
  }
}

// The controllers a "Match" button can tune: (name, "pd" or "phd") in case order.
std::vector<std::pair<std::string, std::string>> GuiApp::match_targets() const {
  const exp::KeyTable& t = session_->keys();
  std::vector<std::pair<std::string, std::string>> out;
  for (const CaseLaw& law : laws_) {
    const auto entry = std::make_pair(law.controller, law.law);
    if (law.controller.empty() || std::find(out.begin(), out.end(), entry) != out.end()) continue;
    const std::string p = "controller." + law.controller;
    if ((law.law == "pd" && t.find(p + ".b") != nullptr) || (law.law == "phd" && t.find(p + ".matched_to") != nullptr)) {
      out.push_back(entry);
    }
  }
  return out;
}

std::string GuiApp::match(const std::string& controller) {
  const auto targets = match_targets();
  const auto it = std::find_if(targets.begin(), targets.end(), [&](const auto& e) { return e.first == controller; });
  if (it == targets.end()) {
    message_ = "match " + controller + ": not a PD or PHD controller of this experiment";
    return message_;
  }
  const std::string p = "controller." + controller;
  std::string key = p + ".b", value = "\"match\"";
  if (it->second == "phd") {
    // k_PD of the PD controller named by matched_to, and this PHD's beta, from the running cases.
    toml::table doc;
    try {
      doc = toml::parse(params_.resolved_toml());
    } catch (const toml::parse_error&) {
    }
    const std::string pd = doc["controller"][controller]["matched_to"].value_or(std::string("pd"));
    double k_pd = NAN, beta = NAN;
    for (int c = 0; c < session_->num_cases(); ++c) {
      if (laws_[c].controller == pd && laws_[c].law == "pd") k_pd = session_->case_parameter(c, "k_Nm_per_rad");
      if (laws_[c].controller == controller) beta = session_->case_parameter(c, "beta");
    }
    if (!std::isfinite(k_pd) || !std::isfinite(beta) || !(beta < 1.0)) {
      message_ = "match " + controller + ": needs the PD controller '" + pd + "' (matched_to) among the cases";
      return message_;
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", k_pd / (1.0 - beta));
    key = p + ".k", value = buf;
  }
  const std::string why = params_.apply(*session_, key, value);
  message_ = why.empty() ? "set " + key + " = " + value : why;
  refresh_laws();
  return why;
}

// ---- Identify ----

void GuiApp::start_identify() {
  if (ident_ && !ident_->finished) return;  // one at a time
  if (session_->kind() != "rod") {
    message_ = "identify: the chirp identification is the rod's (this is a " + session_->kind() + " session)";
    return;
  }
  stop_identify();
  ident_ = std::make_unique<Identification>();
  Identification* id = ident_.get();
  // The worker reads only its copies: the settings as they stand (live tip masses included where the
  // file's keys can hold them, as "Save as experiment" writes them), and the file's name.
  std::vector<std::string> not_held;
  std::string settings = session_->settings_toml(&not_held);
  id->worker = std::thread([id, toml = std::move(settings), source = options_.experiment] {
    try {
      id->result = exp::identify_rod(toml, source, [id](int done, int total) {
        id->done = done, id->total = std::max(1, total);
        return !id->cancel.load();
      });
    } catch (const std::exception& e) {
      id->error = e.what();
    }
    id->cancelled = id->cancel.load();
    id->finished = true;
  });
  message_ = "identifying the current parameters";
  if (!not_held.empty()) message_ += "; at the file's value: " + not_held.front().substr(0, not_held.front().find(": "));
}

void GuiApp::stop_identify() {
  if (!ident_) return;
  ident_->cancel = true;
  if (ident_->worker.joinable()) ident_->worker.join();
}

void GuiApp::window_identify() {
  Identification& id = *ident_;
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.5f), ImGuiCond_FirstUseEver, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(d.x * 0.7f, 760.0f), std::min(d.y * 0.7f, 480.0f)), ImGuiCond_FirstUseEver);
  bool open = true;
  ImGui::Begin("Identify (chirp, eq. 13)", &open, ImGuiWindowFlags_NoCollapse);
  if (!id.finished) {
    const float frac = static_cast<float>(id.done.load()) / static_cast<float>(id.total.load());
    char label[64];
    std::snprintf(label, sizeof label, "case %d of %d", std::min(id.done.load() + 1, id.total.load()), id.total.load());
    ImGui::ProgressBar(frac, ImVec2(-1.0f, 0.0f), label);
    if (ImGui::Button("Cancel")) id.cancel = true;
    ImGui::TextDisabled("the window and the live run go on meanwhile");
  } else {
    if (id.worker.joinable()) id.worker.join();
    if (!id.error.empty()) {
      ImGui::TextColored(ImVec4(0.75f, 0.1f, 0.1f, 1.0f), "%s", id.error.c_str());
    } else if (id.cancelled) {
      ImGui::TextDisabled("cancelled");
    } else {
      std::vector<BodeSeries> series;
      for (std::size_t i = 0; i < id.result.size(); ++i) {
        const exp::RodIdentifiedCase& r = id.result[i];
        BodeSeries b{&r.frf.f_hz, {}, {}, case_color(static_cast<int>(i))};
        for (std::size_t k = 0; k < r.frf.f_hz.size(); ++k) {
          b.measured_dB.push_back(20.0 * std::log10(std::abs(r.frf.h[k])));
          b.model_dB.push_back(20.0 * std::log10(std::abs(r.fit.model(r.frf.f_hz[k]))));
        }
        series.push_back(std::move(b));
      }
      const ImVec2 avail = ImGui::GetContentRegionAvail();
      const float table_h = (static_cast<float>(id.result.size()) + 2.0f) * ImGui::GetFrameHeightWithSpacing();
      plot_bode("bode", ImVec2(avail.x, std::max(120.0f, avail.y - table_h)), series,
                "|H| [dB rad/(N m)]: measured, eq. 13 fit (darker)");
      if (ImGui::BeginTable("fit", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingStretchSame)) {
        for (const char* h : {"case", "zeta (eq. 13)", "f_n [Hz]", "J fit [kg m^2]", "rms log error"}) ImGui::TableSetupColumn(h);
        ImGui::TableHeadersRow();
        for (std::size_t i = 0; i < id.result.size(); ++i) {
          const exp::RodIdentifiedCase& r = id.result[i];
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(case_color(static_cast<int>(i))), "%s", r.name.c_str());
          ImGui::TableNextColumn();
          ImGui::Text("%.4f", r.fit.zeta());
          ImGui::TableNextColumn();
          ImGui::Text("%.3f", r.fit.natural_frequency_hz());
          ImGui::TableNextColumn();
          ImGui::Text("%.4f", r.fit.J);
          ImGui::TableNextColumn();
          ImGui::Text("%.3g", r.fit.rms_log_error);
        }
        ImGui::EndTable();
      }
    }
  }
  ImGui::End();
  if (!open) {
    stop_identify();
    ident_.reset();
  }
}

void GuiApp::start_perturbation(double x_px, double y_px) {
  if (!session_->takes_link_springs()) {
    message_ = "this " + session_->kind() + " session takes no mouse perturbation";
    return;
  }
  const render::Camera cam = camera_.camera();
  const render::Ray ray = render::pixel_ray(cam, view_w_, view_h_, x_px, y_px);
  const std::optional<exp::LinkPick> pick = session_->pick(ray);
  if (!pick) return;
  Perturbation p{*pick, (cam.target_m - cam.eye_m).normalized(), {}};
  p.spring = exp::LinkSpring{.link = pick->link, .point_link_m = pick->point_link_m, .target_world_m = pick->point_world_m,
                             .stiffness_per_s2 = kPerturbStiffness_per_s2};
  try {
    session_->hold_link_spring(pick->case_index, p.spring);
  } catch (const InputError& e) {
    message_ = e.what();
    return;
  }
  perturb_ = p;
  message_ = "pulling " + session_->case_name(pick->case_index) + " / " + pick->link;
}

void GuiApp::drag_perturbation(double x_px, double y_px) {
  const render::Ray ray = render::pixel_ray(camera_.camera(), view_w_, view_h_, x_px, y_px);
  const std::optional<Eigen::Vector3d> target = render::ray_plane(ray, perturb_->pick.point_world_m, perturb_->plane_normal);
  if (!target || (*target - perturb_->spring.target_world_m).norm() < 1e-9) return;
  perturb_->spring.target_world_m = *target;
  session_->hold_link_spring(perturb_->pick.case_index, perturb_->spring);
}

void GuiApp::end_perturbation() {
  if (perturb_ && perturb_->pick.case_index < session_->num_cases()) {
    session_->hold_link_spring(perturb_->pick.case_index, std::nullopt);
  }
  perturb_.reset();
}

void GuiApp::panel_view() {
  // No background ever: the view's image covers the whole window below its title bar.
  const ImGuiWindowFlags tiled = place(layout_.view) | ImGuiWindowFlags_NoBackground;
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::Begin("3D view", nullptr, tiled | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  view_w_ = std::max(16, static_cast<int>(avail.x));
  view_h_ = std::max(16, static_cast<int>(avail.y));
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  // An invisible button takes the mouse (so dragging moves the camera, not the window).
  ImGui::InvisibleButton("view", ImVec2(static_cast<float>(view_w_), static_cast<float>(view_h_)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight | ImGuiButtonFlags_MouseButtonMiddle);
  const ImGuiIO& io = ImGui::GetIO();
  const double mouse_x = io.MousePos.x - p0.x, mouse_y = io.MousePos.y - p0.y;
  if (ImGui::IsItemActivated() && io.MouseDown[0]) {
    // The pick where the button went down, with the modifiers of that moment (left_press_), not
    // where the mouse is by this frame.
    const bool ctrl = left_press_ ? (left_press_->mods & GLFW_MOD_CONTROL) != 0 : io.KeyCtrl;
    if (ctrl && left_press_) start_perturbation(left_press_->x_px - p0.x, left_press_->y_px - p0.y);
    else if (ctrl) start_perturbation(mouse_x, mouse_y);
  }
  left_press_.reset();
  if (ImGui::IsItemActive() && perturb_) {
    drag_perturbation(mouse_x, mouse_y);
  } else if (ImGui::IsItemActive()) {
    if (io.MouseDown[0] && !io.KeyShift) camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
    else camera_.pan(io.MouseDelta.x, io.MouseDelta.y, view_h_);
  }
  if (!ImGui::IsItemActive() && perturb_) end_perturbation();
  view_origin_ = {p0.x, p0.y};
  if (ImGui::IsItemHovered() && io.MouseWheel != 0.0f) camera_.zoom(io.MouseWheel);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p1(p0.x + view_w_, p0.y + view_h_);
  // The texture holds the previous frame's size until draw_view() resizes it; GL's rows are bottom-up.
  dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(view_->texture())), p0, p1, ImVec2(0, 1), ImVec2(1, 0));
  for (int c = 0; c < session_->num_cases(); ++c) {
    dl->AddText(ImVec2(p0.x + 8.0f, p0.y + 8.0f + 17.0f * c), case_color(c), session_->case_name(c).c_str());
  }
  if (video_) {
    dl->AddCircleFilled(ImVec2(p1.x - 18.0f, p0.y + 18.0f), 8.0f, IM_COL32(220, 20, 20, 255));
    dl->AddText(ImVec2(p1.x - 56.0f, p0.y + 10.0f), IM_COL32(220, 20, 20, 255), "REC");
  }
  ImGui::End();
  ImGui::PopStyleVar();
}

void GuiApp::panel_plots() {
  const ImGuiWindowFlags tiled = place(layout_.plots);
  ImGui::Begin("Plots", nullptr, tiled);
  const int n = session_->num_cases();
  double t1 = 0.0;
  for (int c = 0; c < n; ++c)
    if (live_.time_s(c).size() > 0) t1 = std::max(t1, live_.time_s(c).back());
  // The last 10 s; [0, 10] until then.
  t1 = std::max(t1, LiveSignals::kPlotWindow_s);
  const double t0 = t1 - LiveSignals::kPlotWindow_s;
  std::vector<TimeSeries> q, tau;
  for (int c = 0; c < n; ++c) {
    q.push_back({&live_.time_s(c), &live_.q_rad(c), case_color(c), session_->case_name(c)});
    tau.push_back({&live_.time_s(c), &live_.tau_Nm(c), case_color(c), session_->case_name(c)});
  }
  if (!loop_joints_.empty()) {
    ImGui::SetNextItemWidth(14.0f * ImGui::GetFontSize());
    if (ImGui::BeginCombo("joint: q, tau_LL and the loop tau_LL over q_des - q", loop_joints_[loop_joint_].c_str())) {
      for (std::size_t j = 0; j < loop_joints_.size(); ++j) {
        if (ImGui::Selectable(loop_joints_[j].c_str(), static_cast<int>(j) == loop_joint_)) {
          choose_loop_joint(static_cast<int>(j), true);
        }
      }
      ImGui::EndCombo();
    }
  }
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float col_w = avail.x * 0.5f - 4.0f;
  const float row_h = std::max(90.0f, (avail.y - 2.0f * ImGui::GetStyle().ItemSpacing.y) * 0.5f);
  const std::string q_name = channels_.q >= 0 ? session_->channels()[channels_.q] : "q";
  const std::string tau_name = channels_.tau >= 0 ? session_->channels()[channels_.tau] : "tau";
  plot_time_series("q", ImVec2(col_w, row_h), q, t0, t1, q_name.c_str());
  ImGui::SameLine();
  plot_time_series("tau", ImVec2(col_w, row_h), tau, t0, t1, tau_name.c_str());
  // Second row: one loop per case, then the damping table at the right.
  const float table_w = 30.0f * ImGui::GetFontSize();
  const float loops_w = std::max(80.0f, avail.x - table_w - 12.0f);
  const float loop_w = std::min(row_h * 1.4f, loops_w / static_cast<float>(std::max(1, n)) - 4.0f);
  for (int c = 0; c < n; ++c) {
    const LiveDamping& d = live_.damping(c);
    const std::string id = "loop" + std::to_string(c);
    plot_xy(id.c_str(), ImVec2(loop_w, row_h), d.loop_disp_rad, d.loop_tau_Nm, case_color(c),
            session_->case_name(c).c_str(), nullptr, nullptr);
    ImGui::SameLine();
  }
  ImGui::SetCursorPosX(std::max(ImGui::GetCursorPosX(), avail.x - table_w + ImGui::GetStyle().WindowPadding.x));
  ImGui::BeginGroup();
  if (ImGui::BeginTable("damping", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
    const float em = ImGui::GetFontSize();
    ImGui::TableSetupColumn("case", ImGuiTableColumnFlags_WidthFixed, 7.5f * em);
    ImGui::TableSetupColumn("zeta eq.14", ImGuiTableColumnFlags_WidthFixed, 4.5f * em);
    ImGui::TableSetupColumn("model", ImGuiTableColumnFlags_WidthFixed, 9.0f * em);
    ImGui::TableSetupColumn("cycle f", ImGuiTableColumnFlags_WidthFixed, 4.0f * em);
    ImGui::TableSetupColumn("cycles", ImGuiTableColumnFlags_WidthFixed, 3.0f * em);
    ImGui::TableHeadersRow();
    for (int c = 0; c < n; ++c) {
      const LiveDamping& d = live_.damping(c);
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(case_color(c)), "%s", session_->case_name(c).c_str());
      ImGui::TableNextColumn();
      if (std::isfinite(d.zeta)) ImGui::Text("%.4f", d.zeta);
      else ImGui::TextDisabled("-");
      ImGui::TableNextColumn();
      if (std::isfinite(laws_[c].zeta_model)) ImGui::Text("%.4f %s", laws_[c].zeta_model, laws_[c].model_text.c_str());
      else ImGui::TextDisabled("-");
      ImGui::TableNextColumn();
      if (std::isfinite(d.f_hz)) ImGui::Text("%.3g Hz", d.f_hz);
      else ImGui::TextDisabled("-");
      ImGui::TableNextColumn();
      ImGui::Text("%d", d.cycles);
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("loops: tau over q_des - q (hover)");
  if (ImGui::IsItemHovered()) {
    ImGui::SetTooltip("Each case's latest complete cycle: torque over displacement.\n"
                      "zeta = E / (2 pi k q_m^2) on that cycle (eq. 14), beside the model's\n"
                      "beta/pi (PHD) or b/(2 sqrt(kJ)) (PD, where the session publishes b and J).");
  }
  ImGui::EndGroup();
  ImGui::End();
}

void GuiApp::overlay_help() {
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.95f);
  ImGui::Begin("Help", &help_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
  if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg)) {
    for (const ControlInfo& c : controls()) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(c.shortcut.data(), c.shortcut.data() + c.shortcut.size());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(c.what.data(), c.what.data() + c.what.size());
    }
    const char* mouse[][2] = {{"Left drag", "orbit the camera"}, {"Right / middle drag, Shift+left", "pan"}, {"Wheel", "zoom"},
                              {"Ctrl+left drag on a link", "pull it (critically damped spring, drawn as an arrow)"}};
    for (const auto& m : mouse) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(m[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(m[1]);
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("Typed values outside a key's range are refused, with the reason under the field.");
  ImGui::End();
}

void GuiApp::popup_error() {
  if (error_.empty()) return;
  const ImVec2 d = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(d.x * 0.5f, d.y * 0.4f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::min(d.x * 0.8f, 640.0f), 0.0f), ImGuiCond_Always);
  ImGui::Begin("Simulation diverged", nullptr, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(190, 20, 20, 255));
  ImGui::TextWrapped("At t = %.4f s: %s", error_time_s_, error_.c_str());
  ImGui::PopStyleColor();
  ImGui::TextWrapped("Usually gains too stiff for the time step: lower them, then reset.");
  if (ImGui::Button("Reset (Backspace)")) act(Action::kReset);
  ImGui::End();
}

}  // namespace

int run_gui(const GuiOptions& options, const SessionOpener& open) {
  // Everything the user gave is checked before a window opens.
  std::vector<ScriptStep> script;
  if (!options.script.empty()) script = read_script(options.script);
  if (!(options.benchmark_s >= 0.0 && options.benchmark_s <= 3600.0)) {
    throw InputError("--benchmark: expected seconds in (0, 3600], got " + std::to_string(options.benchmark_s));
  }
  std::error_code ec;
  if (!fs::is_directory(options.media_dir, ec)) throw InputError("--media-dir " + options.media_dir + ": no such folder");
  std::unique_ptr<exp::Session> session = open(options.experiment, options.run);
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
    throw InputError("gui: no display (DISPLAY is not set): use `phdlab run` or `phdlab snapshot` for headless "
                     "output, or run the gui under xvfb-run");
  }
  GuiApp app(options, open, std::move(session), std::move(script));
  return app.run();
}

}  // namespace phd::gui
