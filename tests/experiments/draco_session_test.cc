// SPDX-License-Identifier: BSD-3-Clause
// DRACO sessions: a session's ticks are the batch run's (timeseries.csv rows bit for bit), the torso
// payload changes between ticks (the contact forces then carry the new weight), set() refuses bad keys
// and values with the table's messages, reset() reproduces the first ticks. And the key table: every key
// a shipped DRACO file uses is in it, and its constant bounds are the ones the reader enforces.
#include "tests/experiments/input_error_of.h"
#include "experiments/draco_session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "experiments/draco_keys.h"
#include "experiments/draco_media.h"
#include "experiments/experiment.h"
#include "physics/draco_robot.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

RunOptions with(std::vector<std::string> overrides) {
  RunOptions o;
  o.progress = false;
  o.overrides = std::move(overrides);
  return o;
}

std::vector<std::vector<double>> read_csv(const fs::path& path, std::vector<std::string>& header) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) {
      double v = 0.0;
      std::from_chars(cell.data(), cell.data() + cell.size(), v);
      row.push_back(v);
    }
    rows.push_back(row);
  }
  return rows;
}

const std::vector<std::string> kShort{"sim.duration_s=0.3", "disturbance.start_s=0.1",
                                      "cases.controllers=[\"phd_phd\", \"pd_mdd\"]", "output.decimate=1"};

TEST(DracoSession, SteppedTicksAreTheBatchRunsTimeseriesRows) {
  const fs::path out = fs::temp_directory_path() / ("draco_session_rows-" + std::to_string(::getpid()));
  fs::remove_all(out);
  RunOptions o = with(kShort);
  o.out_dir = out.string();
  o.figures = false;
  run_experiment("draco_sine_push", o);
  auto s = open_draco_session("draco_sine_push", with(kShort));
  ASSERT_EQ(s->num_cases(), 2);
  EXPECT_EQ(s->total_ticks(), 300);
  std::vector<std::vector<std::vector<double>>> rows(2);
  std::vector<std::string> header;
  for (int c = 0; c < 2; ++c) {
    header.clear();
    rows[c] = read_csv(out / s->case_name(c) / "timeseries.csv", header);
    ASSERT_EQ(rows[c].size(), 300u);
  }
  ASSERT_EQ(header.size() + 4, s->channels().size());  // + the mouse spring's force and "fell"
  for (std::size_t k = 0; k < header.size(); ++k) EXPECT_EQ(header[k], s->channels()[k]);
  EXPECT_EQ(s->channels().back(), "fell");
  for (int i = 0; i < 300; ++i) {
    s->step();
    for (int c = 0; c < 2; ++c) {
      const auto v = s->sample(c);
      for (std::size_t k = 0; k < header.size(); ++k) {
        ASSERT_EQ(v[k], rows[c][i][k]) << "tick " << i << " case " << c << " " << header[k];
      }
    }
  }
  EXPECT_TRUE(s->done());
  EXPECT_DOUBLE_EQ(s->time_s(), 0.299);
  fs::remove_all(out);
}

// PD dampings matched by impulse overshoot are searched when the session opens, as the batch run does.
TEST(DracoSession, OvershootMatchedCasesAreBuiltAsTheBatchRunBuildsThem) {
  const fs::path out = fs::temp_directory_path() / ("draco_session_match-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::vector<std::string> overrides{"sim.duration_s=3.5", "robot.payloads_kg=[0.0]"};
  RunOptions o = with(overrides);
  o.out_dir = out.string();
  o.figures = false;
  const nlohmann::json summary = run_experiment("draco_hip_impulse", o).summary;
  EXPECT_NE(summary["cases"][0]["law"]["pd_damping_scale"].get<double>(), 1.0);  // a scale was searched
  auto s = open_draco_session("draco_hip_impulse", with(overrides));
  ASSERT_EQ(s->case_name(0), "pd_pd_p0.00kg");
  std::vector<std::string> header;
  const auto rows = read_csv(out / s->case_name(0) / "timeseries.csv", header);
  for (int i = 0; i < 200; ++i) {
    s->step();
    for (std::size_t k = 0; k < header.size(); ++k) ASSERT_EQ(s->sample(0)[k], rows[i][k]) << i << " " << header[k];
  }
  fs::remove_all(out);
}

double weight_on_feet_N(Session& s, int ticks) {
  double sum = 0.0;
  for (int i = 0; i < ticks; ++i) {
    s.step();
    sum += s.value(0, "sim_left_foot_fz_N") + s.value(0, "sim_right_foot_fz_N");
  }
  return sum / ticks;
}

TEST(DracoSession, ThePayloadChangesBetweenTicks) {
  auto s = open_draco_session("draco_stand", with({"cases.controllers=[\"phd_phd\"]", "sim.duration_s=5"}));
  const auto model = physics::draco::load(physics::draco::kUrdfPath[0] == '/' ? physics::draco::kUrdfPath
                                                                               : data_dir() + "/" + physics::draco::kUrdfPath,
                                          false);
  double m_kg = 0.0;
  for (const auto& l : model->links) m_kg += l.inertial.mass_kg;
  s->step(500);
  const double before = weight_on_feet_N(*s, 300);
  EXPECT_NEAR(before, m_kg * 9.81, 0.02 * m_kg * 9.81);
  s->set("robot.payloads_kg", "[10.0]");
  EXPECT_EQ(s->case_name(0), "phd_phd_p10.00kg");
  s->step(1200);
  const double after = weight_on_feet_N(*s, 300);
  EXPECT_NEAR(after, (m_kg + 10.0) * 9.81, 0.02 * (m_kg + 10.0) * 9.81);
  EXPECT_EQ(s->value(0, "fell"), 0.0);
  EXPECT_NE(s->resolved_toml().find("payloads_kg = [10.0]"), std::string::npos);
}

// "Save as experiment": a payload or a controller set per case is saved in robot.payloads_kg or
// cases.controllers when every case of its slot carries it; else the case is named as not saved.
TEST(DracoSession, SavedSettingsFoldTheLivePayloadsAndControllersIntoTheFile) {
  auto s = open_draco_session("draco_stand", with({"cases.controllers=[\"phd_phd\", \"pd_mdd\"]", "sim.duration_s=1"}));
  s->step(5);
  auto keys = [](const std::string& text) { return text.substr(text.find("\n\n")); };  // "# Source:" aside
  std::vector<std::string> not_saved;
  s->input("payload", {{"payload_kg", 5.0}}, 1);
  EXPECT_EQ(s->settings_toml(&not_saved), s->resolved_toml());
  ASSERT_EQ(not_saved.size(), 1u);
  EXPECT_EQ(not_saved[0].rfind("pd_mdd_p0.00kg's payload 5 kg: robot.payloads_kg[0] is every controller's (move all its cases together)", 0), 0u)
      << not_saved[0];

  s->input("payload", {{"payload_kg", 5.0}}, 0);
  s->input("controller", {{"controller", 1.0}}, 0);  // the cases swap controllers: a new order of the list
  s->input("controller", {{"controller", 0.0}}, 1);
  not_saved.clear();
  const std::string saved = s->settings_toml(&not_saved);
  EXPECT_TRUE(not_saved.empty()) << not_saved.front();
  EXPECT_NE(saved.find("payloads_kg = [5.0]"), std::string::npos) << saved;
  EXPECT_NE(saved.find("controllers = [\"pd_mdd\", \"phd_phd\"]"), std::string::npos) << saved;
  const fs::path dir = fs::path(::testing::TempDir()) / ("phdlab_draco_save_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "saved.toml").string();
  std::ofstream(path) << saved;
  const auto again = open_draco_session(path, with({}));
  EXPECT_EQ(keys(again->resolved_toml()), keys(saved));
  for (int c = 0; c < s->num_cases(); ++c) {
    EXPECT_EQ(again->case_parameter(c, "payload_kg"), 5.0);
    EXPECT_EQ(again->case_name(c).substr(0, 6), s->case_parameter(c, "controller") == 1.0 ? "pd_mdd" : "phd_ph");
  }

  s->input("controller", {{"controller", 1.0}}, -1);  // both run pd_mdd: the list names each controller once
  not_saved.clear();
  EXPECT_NE(s->settings_toml(&not_saved).find("controllers = [\"phd_phd\", \"pd_mdd\"]"), std::string::npos);
  ASSERT_EQ(not_saved.size(), 1u);
  EXPECT_NE(not_saved[0].find("phd_phd_p0.00kg's controller pd_mdd: cases.controllers[0] cannot repeat another element's controller"),
            std::string::npos) << not_saved[0];
  fs::remove_all(dir);
}

TEST(DracoSession, BadKeysAndValuesGetTheTablesMessages) {
  auto s = open_draco_session("draco_stand", with({"cases.controllers=[\"phd_phd\"]", "sim.duration_s=1"}));
  s->step(10);
  const std::string toml = s->resolved_toml();
  std::string e = error_of([&] { s->set("controller.phd_phd.ll_beta", "[1.5]"); });
  EXPECT_NE(e.find("controller.phd_phd.ll_beta[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 0.999]"), std::string::npos) << e;
  e = error_of([&] { s->set("wbc.qdd_weight", "0.0"); });
  EXPECT_NE(e.find("key 'wbc.qdd_weight': expected a number in [1e-06, 1e+06]"), std::string::npos) << e;
  e = error_of([&] { s->set("disturbance.type", "\"shove\""); });
  EXPECT_NE(e.find("disturbance.type"), std::string::npos) << e;
  e = error_of([&] { s->set("wbc.no_such_weight", "1.0"); });
  EXPECT_NE(e.find("'wbc.no_such_weight': not a key"), std::string::npos) << e;
  e = error_of([&] { s->set("sim.dt_s", "0.002"); });
  EXPECT_NE(e.find("cannot change while the session runs: reset"), std::string::npos) << e;
  e = error_of([&] { s->set("robot.payloads_kg", "[0.0, 5.0]"); });
  EXPECT_NE(e.find("robot.payloads_kg"), std::string::npos) << e;
  EXPECT_EQ(s->resolved_toml(), toml);  // nothing applied
  EXPECT_EQ(s->tick(), 10);
  s->reset();
  s->set("sim.dt_s", "0.002");  // at tick 0 every key may change
  EXPECT_EQ(s->total_ticks(), 500);
}

TEST(DracoSession, ResetReproducesTheFirstTicks) {
  auto s = open_draco_session("draco_sine_push", with({"cases.controllers=[\"pd_pd\"]", "disturbance.start_s=0.01"}));
  std::vector<std::vector<double>> first;
  for (int i = 0; i < 40; ++i) {
    s->step();
    first.emplace_back(s->sample(0).begin(), s->sample(0).end());
  }
  s->set("disturbance.amplitude_N", "80.0");
  s->step(5);
  EXPECT_EQ(s->value(0, "push_force_z_N"), 80.0 * std::sin(2.0 * M_PI * (0.044 - 0.01) / 1.0));
  const double a_N = *toml::parse_file(resolve_experiment("draco_sine_push"))["disturbance"]["amplitude_N"].value<double>();
  s->set("disturbance.amplitude_N", Config::format_number(a_N));
  s->reset();
  EXPECT_EQ(s->tick(), 0);
  for (int i = 0; i < 40; ++i) {
    s->step();
    const auto v = s->sample(0);
    ASSERT_EQ(std::vector<double>(v.begin(), v.end()), first[i]) << "tick " << i;
  }
  const render::Scene scene = s->scene();
  EXPECT_FALSE(scene.items.empty());
}

// ---- the key table ----

void collect_keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      collect_keys(*sub, key, out);
    } else {
      out.push_back(key);
    }
  }
}

TEST(DracoKeys, EveryKeyOfTheShippedFilesIsInTheTable) {
  for (const char* name : {"draco_stand", "draco_sine_push", "draco_hip_impulse"}) {
    std::vector<std::string> keys;
    collect_keys(toml::parse_file(resolve_experiment(name)), "", keys);
    EXPECT_GT(keys.size(), 40u);
    for (const std::string& k : keys) {
      if (k.rfind("render.", 0) == 0) continue;  // the shared media keys (read_media_spec)
      EXPECT_NE(draco_keys().find(k), nullptr) << name << ": " << k;
    }
  }
  EXPECT_NE(draco_keys().to_text().find("controller.<name>.ll_beta"), std::string::npos);
}

// The overrides that make the reader read a concrete key of `pattern`: a controller "x" with the laws
// that read it, the disturbance that reads it.
std::vector<std::string> setup_for(const std::string& pattern) {
  const std::string field = pattern.substr(pattern.rfind('.') + 1);
  std::vector<std::string> o;
  if (pattern.rfind("controller.", 0) == 0) {
    const bool acc_phd = field == "acc_beta" || field == "acc_n_radps2" || field == "acc_d_radps";
    const bool ll_phd = field == "ll_beta" || field == "ll_n_Nm" || field == "ll_d_radps";
    o = {"cases.controllers=[\"x\"]", std::string("controller.x.acceleration=") + (acc_phd ? "\"phd\"" : "\"pd\""),
         std::string("controller.x.low_level=") + (ll_phd ? "\"phd\"" : field == "ll_zeta" ? "\"mass_dependent\"" : "\"pd\"")};
  }
  for (const char* k : {"amplitude_N", "frequency_hz", "start_s", "skip_cycles"}) {
    if (pattern == std::string("disturbance.") + k) o.push_back("disturbance.type=\"sine_push\"");
  }
  for (const char* k : {"impulse_rad_s", "time_s", "width_s", "detrend_s"}) {
    if (pattern == std::string("disturbance.") + k) o.push_back("disturbance.type=\"torso_pitch_impulse\"");
  }
  return o;
}

void read_all(std::vector<std::string> overrides) {
  Config c = Config::load_file(resolve_experiment("draco_stand"), overrides);
  for (const char* k : {"name", "description", "kind"}) c.get_string(k, std::string());  // read by the runner
  c.get_int("seed", 1);
  const DracoSpec spec = read_draco_spec(c);
  read_analysis(c, *physics::draco::load(spec.urdf_path, false));
  read_media_spec(c, draco_media_defaults());
  c.check_unknown_keys();
}

TEST(DracoKeys, TheTablesConstantBoundsAreTheOnesTheReaderEnforces) {
  int checked = 0;
  for (const KeySpec& k : draco_keys().keys()) {
    if (k.type != KeyType::kNumber && k.type != KeyType::kInteger && k.type != KeyType::kNumbers) continue;
    if (k.key == "seed") continue;  // read by the experiment runner, any integer
    const std::string key = k.key.rfind("controller.<name>.", 0) == 0 ? "controller.x." + k.key.substr(18) : k.key;
    const std::vector<std::string> base = setup_for(k.key);
    for (int side : {-1, 1}) {
      const double bound = side < 0 ? k.min : k.max;
      if (!std::isfinite(bound)) continue;
      double outside = k.type == KeyType::kInteger ? bound + side : std::nextafter(bound, side * HUGE_VAL);
      std::string text = k.type == KeyType::kInteger ? std::to_string(static_cast<long long>(outside))
                                                      : Config::format_number(outside);
      if (k.type != KeyType::kInteger && text.find_first_of(".eE") == std::string::npos) text += ".0";
      if (k.type == KeyType::kNumbers) text = "[" + text + "]";
      std::vector<std::string> o = base;
      o.push_back(key + "=" + text);
      const std::string e = error_of([&] { read_all(o); });
      EXPECT_NE(e.find(key), std::string::npos) << key << " = " << text << ": " << e;
      ++checked;
      if (!k.range_note.empty()) continue;  // other keys narrow the range: the bound itself may be refused
      // The bound itself is allowed: the reader enforces no narrower range than the table's.
      text = k.type == KeyType::kInteger ? std::to_string(static_cast<long long>(bound)) : Config::format_number(bound);
      if (k.type != KeyType::kInteger && text.find_first_of(".eE") == std::string::npos) text += ".0";
      if (k.type == KeyType::kNumbers) text = "[" + text + "]";
      o.back() = key + "=" + text;
      const std::string at = error_of([&] { read_all(o); });
      EXPECT_EQ(at.find("key '" + key), std::string::npos) << key << " = " << text << ": " << at;
    }
    EXPECT_EQ(error_of([&] { read_all(base); }), "") << k.key;  // the defaults are allowed
  }
  EXPECT_GT(checked, 60);
}

}  // namespace
}  // namespace phd::exp
