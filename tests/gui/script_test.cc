// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/script.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "physics/errors.h"

namespace phd::gui {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/gui_script_" + name + ".toml";
  std::ofstream(path) << text;
  return path;
}

TEST(Script, ReadsEveryKindOfStep) {
  const auto steps = read_script(write("ok", R"(
[[step]]
set = "controller.phd.beta"
value = "0.2"
[[step]]
press = "run_pause"
[[step]]
ticks = 1000
[[step]]
frames = 3
[[step]]
wait_file = "go"
timeout_s = 5
[[step]]
screenshot = "a.png"
[[step]]
window_screenshot = "w.png"
[[step]]
state = "s.json"
[[step]]
quit = true
)"));
  ASSERT_EQ(steps.size(), 9u);
  EXPECT_EQ(steps[0].kind, ScriptStep::Kind::kSet);
  EXPECT_EQ(steps[0].key, "controller.phd.beta");
  EXPECT_EQ(steps[0].value, "0.2");
  EXPECT_EQ(steps[1].action, Action::kRunPause);
  EXPECT_EQ(steps[2].count, 1000);
  EXPECT_EQ(steps[4].timeout_s, 5.0);
  EXPECT_EQ(steps[6].kind, ScriptStep::Kind::kWindowScreenshot);
  EXPECT_EQ(steps[8].kind, ScriptStep::Kind::kQuit);
}

TEST(Script, ReadsAnInputStepWithItsArgumentsAndCase) {
  const auto steps = read_script(write("input", R"(
[[step]]
input = "sine"
args = { f_hz = 0.66, amplitude_Nm = 0.3 }
case = 2
[[step]]
input = "stop"
[[step]]
match = "pd"
[[step]]
wait = "identify"
timeout_s = 7
)"));
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[3].kind, ScriptStep::Kind::kWaitIdentify);
  EXPECT_EQ(steps[3].timeout_s, 7.0);
  EXPECT_EQ(steps[2].kind, ScriptStep::Kind::kMatch);
  EXPECT_EQ(steps[2].key, "pd");
  EXPECT_EQ(steps[0].kind, ScriptStep::Kind::kInput);
  EXPECT_EQ(steps[0].key, "sine");
  EXPECT_EQ(steps[0].args, (std::map<std::string, double>{{"amplitude_Nm", 0.3}, {"f_hz", 0.66}}));
  EXPECT_EQ(steps[0].case_index, 2);
  EXPECT_TRUE(steps[1].args.empty());
  EXPECT_EQ(steps[1].case_index, -1);
}

void expect_refused(const std::string& name, const std::string& text, const std::string& words) {
  try {
    read_script(write(name, text));
    ADD_FAILURE() << name << ": accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(words), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Script, RefusesBadStepsNamingTheStep) {
  expect_refused("unknown_control", "[[step]]\npress = \"jump\"\n", "step 1 (line 1): unknown control 'jump'");
  expect_refused("two_actions", "[[step]]\nticks = 3\nframes = 2\n", "one action per step");
  expect_refused("no_value", "[[step]]\nset = \"a.b\"\n", "needs 'value'");
  expect_refused("ticks_zero", "[[step]]\nticks = 0\n", "'ticks' expects an integer");
  expect_refused("extra_key", "[[step]]\nquit = true\nspeed = 2\n", "unknown key 'speed'");
  expect_refused("input_args", "[[step]]\ninput = \"sine\"\nargs = 3\n", "'args' expects a table of numbers");
  expect_refused("input_arg", "[[step]]\ninput = \"sine\"\nargs = { f_hz = \"x\" }\n", "args.f_hz expects a number");
  expect_refused("input_case", "[[step]]\ninput = \"sine\"\ncase = -2\n", "'case' expects a case index");
  expect_refused("wait_what", "[[step]]\nwait = \"rain\"\n", "'wait' expects \"identify\"");
  expect_refused("empty", "", "at least one [[step]]");
  expect_refused("syntax", "[[step]\n", ":1:");
  expect_refused("top", "ticks = 3\n", "unknown top-level key 'ticks'");
  EXPECT_THROW(read_script("/nonexistent/script.toml"), InputError);
}

}  // namespace
}  // namespace phd::gui
