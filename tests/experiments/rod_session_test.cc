// SPDX-License-Identifier: BSD-3-Clause
// A rod session steps every case of a file tick by tick: its samples are the batch run's, a parameter
// change takes effect at the next tick, bad changes are refused with the key table's messages.
#include "tests/experiments/input_error_of.h"
#include "experiments/rod_session.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "experiments/csv_stream.h"
#include "experiments/rod_keys.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

namespace fs = std::filesystem;

std::unique_ptr<Session> open(const std::string& name, std::vector<std::string> overrides = {}) {
  RunOptions o;
  o.overrides = std::move(overrides);
  return open_rod_session(resolve_experiment(name), o);
}

int case_index(const Session& s, const std::string& name) {
  for (int c = 0; c < s.num_cases(); ++c) {
    if (s.case_name(c) == name) return c;
  }
  throw std::runtime_error("no case " + name);
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(RodSession, ChannelsAreTheTimeseriesColumnsWithUnits) {
  const auto s = open("rod_chirp", {"sim.duration_s=3.0"});
  EXPECT_EQ(s->kind(), "rod");
  EXPECT_EQ(s->num_cases(), 4);
  EXPECT_EQ(s->total_ticks(), 3000);
  EXPECT_EQ(s->channels().front(), "t_s");
  EXPECT_EQ(s->channels().back(), "tau_applied_Nm");
  EXPECT_EQ(s->sample(0).size(), s->channels().size());
  EXPECT_EQ(&s->keys(), &rod_keys());
}

TEST(RodSession, BetaChangedBetweenTwoTicksGivesTheNewLawsTorqueAtTheNextTick) {
  const auto s = open("rod_chirp", {"sim.duration_s=5.0"});
  const int phd = case_index(*s, "phd_m0.66kg");
  s->step(1000);
  EXPECT_EQ(s->tick(), 1000);
  EXPECT_DOUBLE_EQ(s->time_s(), 0.999);
  s->set("controller.phd.beta", "0.2");
  s->step(1);
  ctrl::JointImpedance law;
  law.type = ctrl::ImpedanceType::Phd;
  law.phd.k_Nm_per_rad = 20.0;
  law.phd.beta = 0.2;
  law.phd.n_Nm = 0.0;
  law.phd.d_rad_s = 0.0005;
  const double dq = s->value(phd, "dq_rad"), dqd = s->value(phd, "dqd_rad_s");
  const ctrl::ImpedanceTorque expected = law.torque(dq, dqd);
  EXPECT_EQ(s->value(phd, "tau_controller_Nm"), expected.total_Nm());
  EXPECT_EQ(s->value(phd, "tau_damping_Nm"), expected.damping_Nm);
  law.phd.beta = 0.3;  // the old law gives another torque: the change did reach this tick
  EXPECT_NE(s->value(phd, "tau_controller_Nm"), law.torque(dq, dqd).total_Nm());
  EXPECT_NE(s->resolved_toml().find("beta = 0.2"), std::string::npos);
}

// Steps a session to the end and writes its samples as the batch writes timeseries.csv.
void expect_session_equals_batch(const std::string& name, const std::vector<std::string>& overrides) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("phdlab_rod_session_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  RunOptions o;
  o.overrides = overrides;
  o.out_dir = (dir / "batch").string();
  o.figures = false;
  o.progress = false;
  o.jobs = 2;
  run_experiment(name, o);
  const auto s = open(name, overrides);
  std::vector<std::unique_ptr<CsvStream>> csv;
  for (int c = 0; c < s->num_cases(); ++c) {
    fs::create_directories(dir / "session");
    const std::string path = (dir / "session" / (s->case_name(c) + ".csv")).string();
    csv.push_back(std::make_unique<CsvStream>(path, path, s->channels()));
  }
  while (!s->done()) {
    s->step(1);
    for (int c = 0; c < s->num_cases(); ++c) csv[c]->row(s->sample(c).data());
  }
  for (auto& f : csv) f->close();
  for (int c = 0; c < s->num_cases(); ++c) {
    const auto batch = lines_of(dir / "batch" / s->case_name(c) / "timeseries.csv");
    const auto live = lines_of(dir / "session" / (s->case_name(c) + ".csv"));
    ASSERT_EQ(batch.size(), static_cast<std::size_t>(s->total_ticks()) + 1) << s->case_name(c);
    ASSERT_EQ(live.size(), batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) ASSERT_EQ(live[i], batch[i]) << name << " " << s->case_name(c) << " row " << i;
  }
  fs::remove_all(dir);
}

TEST(RodSession, SteppedToTheEndGivesTheBatchRunsTimeseriesBitForBit) {
  expect_session_equals_batch("rod_chirp", {"sim.duration_s=3.0"});       // PD b = "match" identified as the batch does
  expect_session_equals_batch("rod_hardware", {"sim.duration_s=3.0"});    // noise, filter, limit, compensation error: seeds
  expect_session_equals_batch("rod_step", {"sim.duration_s=2.0", "sim.engine=\"rk4\""});
}

TEST(RodSession, BadChangesAreRefusedWithTheKeyTablesMessagesAndChangeNothing) {
  const auto s = open("rod_chirp", {"sim.duration_s=3.0"});
  s->step(10);
  const std::string beta = error_of([&] { s->set("controller.phd.beta", "1.5"); });
  EXPECT_NE(beta.find("key 'controller.phd.beta': expected " + rod_keys().at("controller.phd.beta").check(1.5)), std::string::npos)
      << beta;
  EXPECT_NE(error_of([&] { s->set("controller.phd.betta", "0.3"); }).find("unknown key 'controller.phd.betta'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s->set("controller.pd.b", "\"fast\""); }).find("\"match\""), std::string::npos);
  EXPECT_NE(error_of([&] { s->set("excitation.type", "\"sine\""); }).find("\"chirp\", \"impulse\", \"none\""),
            std::string::npos);
  const std::string dt = error_of([&] { s->set("sim.dt_s", "0.002"); });
  EXPECT_NE(dt.find("cannot change while the session runs; reset() it first"), std::string::npos) << dt;
  EXPECT_NE(error_of([&] { s->set("robot.tip_masses_kg", "[0.66]"); }).find("changes the cases"), std::string::npos);
  EXPECT_EQ(s->resolved_toml().find("betta"), std::string::npos);
  EXPECT_NE(s->resolved_toml().find("beta = 0.3"), std::string::npos);
  // At t = 0 every key can change (the cases are rebuilt).
  s->reset();
  s->set("sim.dt_s", "0.002");
  EXPECT_EQ(s->total_ticks(), 1500);
}

TEST(RodSession, ResetReturnsToTimeZeroAndReproducesTheFirstTicks) {
  const auto s = open("rod_hardware", {"sim.duration_s=3.0"});  // noise: the seeds restart too
  std::vector<std::vector<double>> first;
  for (int k = 0; k < 200; ++k) {
    s->step(1);
    first.emplace_back(s->sample(0).begin(), s->sample(0).end());
  }
  s->step(500);
  s->reset();
  EXPECT_EQ(s->tick(), 0);
  EXPECT_EQ(s->time_s(), 0.0);
  for (int k = 0; k < 200; ++k) {
    s->step(1);
    ASSERT_EQ(std::vector<double>(s->sample(0).begin(), s->sample(0).end()), first[k]) << "tick " << k;
  }
}

TEST(RodSession, TipMassChangesLiveWithTheStateKept) {
  RodSpec spec;
  spec.urdf_path = data_dir() + "/assets/rod/rod.urdf";
  spec.duration_s = 5.0;
  RodCase c;
  c.name = "phd";
  c.law.type = ctrl::ImpedanceType::Phd;
  c.law.phd.k_Nm_per_rad = 20.0;
  RodCaseSim sim(spec, c, load_rod_model(spec, 0.66), 1);
  for (int k = 0; k < 1500; ++k) sim.step();
  const double q = sim.q_rad(), J1 = sim.inertia_kgm2();
  sim.set_model(load_rod_model(spec, 4.56), 4.56);
  EXPECT_EQ(sim.q_rad(), q);
  EXPECT_GT(sim.inertia_kgm2(), 5.0 * J1);
  const RodSample& next = sim.step();
  EXPECT_EQ(next.q_rad, q);
  EXPECT_EQ(next.tau_gravity_Nm,
            physics::single_dof_dynamics(*load_rod_model(spec, 4.56), Eigen::Isometry3d::Identity(),
                                         Eigen::Vector3d(0.0, 0.0, -9.81))
                .gravity_torque_Nm(q));
  EXPECT_EQ(next.tau_gcomp_Nm, -next.tau_gravity_Nm);  // compensation follows the new mass

  // Through a session: the case keeps its name, the resolved file says the new mass.
  const auto s = open("rod_step", {"sim.duration_s=2.0"});
  s->step(600);
  s->set("robot.tip_masses_kg", "[1.5, 4.56]");
  s->step(1);
  EXPECT_EQ(s->case_name(0), "pd_m0.66kg");
  EXPECT_NE(s->resolved_toml().find("tip_masses_kg = [1.5, 4.56]"), std::string::npos);
}

// "Save as experiment": a tip mass moved live is saved in robot.tip_masses_kg when every case of its
// mass index carries it; else the file keeps its mass and the case is named as not saved.
TEST(RodSession, SavedSettingsFoldTheLiveTipMassesIntoTheFile) {
  const auto s = open("rod_step", {"sim.duration_s=2.0", "cases.controllers=[\"pd\", \"phd\"]"});
  s->step(10);
  const int pd = case_index(*s, "pd_m4.56kg"), phd = case_index(*s, "phd_m4.56kg");
  s->input("tip_mass", {{"tip_mass_kg", 6.0}}, pd);
  std::vector<std::string> not_saved;
  const std::string one = s->settings_toml(&not_saved);
  EXPECT_EQ(one, s->resolved_toml());  // the file keeps 4.56
  ASSERT_EQ(not_saved.size(), 1u);
  EXPECT_EQ(not_saved[0].rfind("pd_m4.56kg's tip mass 6 kg: robot.tip_masses_kg[1] is every controller's (move all its cases together)", 0), 0u)
      << not_saved[0];

  s->input("tip_mass", {{"tip_mass_kg", 6.0}}, phd);
  not_saved.clear();
  const std::string both = s->settings_toml(&not_saved);
  EXPECT_TRUE(not_saved.empty()) << not_saved.front();
  const fs::path dir = fs::path(::testing::TempDir()) / ("phdlab_rod_save_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "saved.toml").string();
  std::ofstream(path) << both;
  Config c = Config::load_file(path);
  const RodSpec spec = read_rod_spec(c);
  std::vector<double> masses;
  for (const RodCase& rc : spec.cases) masses.push_back(rc.tip_mass_kg);
  EXPECT_EQ(masses, (std::vector<double>{0.66, 6.0, 0.66, 6.0}));
  // The saved file opens to the session's settings: the same keys, the same mass on every case.
  auto keys = [](const std::string& text) { return text.substr(text.find("\n\n")); };  // "# Source:" aside
  RunOptions o;
  const auto again = open_rod_session(path, o);
  EXPECT_EQ(keys(again->resolved_toml()), keys(both));
  EXPECT_EQ(again->settings_toml(), again->resolved_toml());
  for (int k = 0; k < s->num_cases(); ++k) EXPECT_EQ(again->case_parameter(k, "tip_mass_kg"), s->case_parameter(k, "tip_mass_kg"));

  // A mass another index has already cannot be saved (the masses are distinct).
  s->input("tip_mass", {{"tip_mass_kg", 0.66}}, pd);
  s->input("tip_mass", {{"tip_mass_kg", 0.66}}, phd);
  not_saved.clear();
  EXPECT_EQ(keys(s->settings_toml(&not_saved)), keys(s->resolved_toml()));  // [0.66, 4.56]: 0.66 is taken by index 0
  ASSERT_EQ(not_saved.size(), 2u);
  EXPECT_NE(not_saved[0].find("robot.tip_masses_kg[1] cannot repeat another element's mass"), std::string::npos) << not_saved[0];
  fs::remove_all(dir);
}

TEST(RodSession, SceneShowsEveryRigFromTheLiveState) {
  const auto s = open("rod_step", {"sim.duration_s=2.0"});
  const render::Scene a = s->scene();
  s->step(900);  // after the step of q_des at 0.5 s
  const render::Scene b = s->scene();
  ASSERT_FALSE(a.items.empty());
  ASSERT_EQ(a.items.size(), b.items.size());
  EXPECT_EQ(a.markers.size(), static_cast<std::size_t>(s->num_cases()));  // a centre-of-mass ball per rig
  EXPECT_NE(a.markers[0].position_m, b.markers[0].position_m);
}

}  // namespace
}  // namespace phd::exp
