// DRACO experiments (Section IV): balance of every controller flavour on short stand and push runs, a
// hard push that makes the robot fall (reported, not garbage), bad input, determinism.
#include "experiments/draco_experiment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "experiments/experiment.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

RunOptions quiet(std::vector<std::string> overrides = {}) {
  RunOptions o;
  o.progress = false;
  o.write_outputs = false;
  o.overrides = std::move(overrides);
  return o;
}

void expect_balanced(const nlohmann::json& s) {
  ASSERT_EQ(s["cases"].size(), 3u);
  for (const auto& c : s["cases"]) {
    const auto& b = c["balance"];
    SCOPED_TRACE(c["name"].get<std::string>());
    EXPECT_FALSE(c["fell"].get<bool>());
    EXPECT_LE(b["max_torso_height_error_m"].get<double>(), 0.03);
    EXPECT_LE(b["max_foot_slip_m"].get<double>(), 0.01);
    EXPECT_LE(b["max_foot_tilt_deg"].get<double>(), 2.0);
    EXPECT_EQ(b["qp_failures"].get<long>(), 0);
    EXPECT_TRUE(b["ok"].get<bool>());
  }
}

TEST(DracoExperiment, ShortStandBalancesEveryFlavour) {
  expect_balanced(run_experiment("draco_stand", quiet({"sim.duration_s=4"})).summary);
}

// The shipped 30 s stand, once.
TEST(DracoExperiment, DefaultThirtySecondStandBalancesEveryFlavour) {
  expect_balanced(run_experiment("draco_stand", quiet()).summary);
}

TEST(DracoExperiment, ShortPushAtTheDefaultAmplitudeBalancesEveryFlavour) {
  const nlohmann::json s = run_experiment("draco_sine_push", quiet({"sim.duration_s=5"})).summary;
  expect_balanced(s);
  for (const auto& c : s["cases"]) {
    // Two full push cycles after the skipped ones, loops on every requested joint.
    EXPECT_EQ(c["loops"]["l_knee"]["cycles"].get<int>(), 2) << c["name"];
    EXPECT_EQ(c["loop_energy_J"].size(), 8u);
    for (const auto& [joint, e] : c["loop_energy_J"].items()) EXPECT_TRUE(std::isfinite(e.get<double>())) << joint;
  }
}

TEST(DracoExperiment, AHardPushMakesTheRobotFallAndTheRunReportsIt) {
  const nlohmann::json s =
      run_experiment("draco_sine_push", quiet({"sim.duration_s=4", "cases.controllers=[\"pd_mdd\"]",
                                               "disturbance.amplitude_N=1500", "disturbance.frequency_hz=0.5"}))
          .summary;
  ASSERT_EQ(s["cases"].size(), 1u);
  const auto& c = s["cases"][0];
  EXPECT_TRUE(c["fell"].get<bool>());
  EXPECT_GT(c["fall_time_s"].get<double>(), 1.0);
  EXPECT_LT(c["simulated_s"].get<double>(), 4.0);
  EXPECT_FALSE(c["fall_reason"].get<std::string>().empty());
  EXPECT_FALSE(c["balance"]["ok"].get<bool>());
}

void expect_input_error(const std::string& experiment, const std::string& override_kv, const std::string& key) {
  try {
    run_experiment(experiment, quiet({override_kv}));
    ADD_FAILURE() << "no InputError for " << override_kv;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(experiment + ".toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(DracoExperiment, BadInputIsAnInputErrorNamingFileAndKey) {
  expect_input_error("draco_sine_push", "analysis.loop_joints=[\"l_knee\", \"l_elbow\"]", "analysis.loop_joints");
  expect_input_error("draco_hip_impulse", "analysis.knee_joint=\"knee\"", "analysis.knee_joint");
  expect_input_error("draco_stand", "robot.payload_link=\"backpack\"", "robot.payload_link");
  expect_input_error("draco_hip_impulse", "robot.payloads_kg=[0.0, -5.0]", "robot.payloads_kg");
  expect_input_error("draco_stand", "wbc.qdd_weight=0.0", "wbc.qdd_weight");
  expect_input_error("draco_stand", "wbc.normal_force_weight=-0.01", "wbc.normal_force_weight");
  expect_input_error("draco_stand", "wbc.torque_max_Nm=-200.0", "wbc.torque_max_Nm");
  expect_input_error("draco_stand", "controller.pd_pd.match_to=\"pd_mdd\"", "controller.pd_pd.match_to");
  expect_input_error("draco_stand", "controller.phd_phd.ll_beta=[0.6, 0.6]", "controller.phd_phd.ll_beta");
  expect_input_error("draco_stand", "controller.phd_phd.low_level=\"pid\"", "controller.phd_phd.low_level");
  expect_input_error("draco_stand", "controller.phd_phd.acc_bta=[0.6]", "controller.phd_phd.acc_bta");
}

// Everything but the wall-clock QP timings is bit-identical between two runs of the same file.
TEST(DracoExperiment, SameFileGivesIdenticalNumbers) {
  auto strip = [](nlohmann::json s) {
    for (auto& c : s["cases"]) c["qp"].erase("solve_time_wall_clock_us");
    return s.dump();
  };
  const auto opt = quiet({"sim.duration_s=0.5", "disturbance.time_s=0.2"});
  EXPECT_EQ(strip(run_experiment("draco_hip_impulse", opt).summary),
            strip(run_experiment("draco_hip_impulse", opt).summary));
}

}  // namespace
}  // namespace phd::exp
