// SPDX-License-Identifier: BSD-3-Clause
// DRACO experiments (Section IV): balance of every controller flavour on short stand and push runs, a
// hard push that makes the robot fall (reported, not garbage), bad input, determinism.
#include "experiments/draco_experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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

void expect_balanced(const nlohmann::json& s, size_t cases = 3) {
  ASSERT_EQ(s["cases"].size(), cases);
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

// The shipped 30 s stand, once, with PHD at both levels (the short stand above covers every flavour).
TEST(DracoExperiment, ThirtySecondStandBalancesWithPhdAtBothLevels) {
  expect_balanced(run_experiment("draco_stand", quiet({"cases.controllers=[\"phd_phd\"]"})).summary, 1);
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
  expect_input_error("draco_hip_impulse", "robot.payloads_kg=[0.0, -5.0]", "robot.payloads_kg[1]");  // the bad element
  expect_input_error("draco_stand", "wbc.qdd_weight=0.0", "wbc.qdd_weight");
  expect_input_error("draco_stand", "wbc.normal_force_weight=-0.01", "wbc.normal_force_weight");
  expect_input_error("draco_stand", "wbc.torque_max_Nm=-200.0", "wbc.torque_max_Nm");
  expect_input_error("draco_stand", "controller.pd_pd.match_to=\"pd_mdd\"", "controller.pd_pd.match_to");
  expect_input_error("draco_stand", "controller.phd_phd.ll_beta=[0.6, 0.6]", "controller.phd_phd.ll_beta");
  expect_input_error("draco_stand", "controller.phd_phd.low_level=\"pid\"", "controller.phd_phd.low_level");
  expect_input_error("draco_stand", "controller.phd_phd.acc_bta=[0.6]", "controller.phd_phd.acc_bta");
  expect_input_error("draco_stand", "robot.control_model=\"pinocchio\"", "robot.control_model");
}

// The WBC's model from MuJoCo (default) or DART: the same closed loop to round-off. Over a 2 s push with
// contact switching the balance figures and loop energies agree to 1e-8 (measured: ~5e-10).
TEST(DracoExperiment, MujocoAndDartControlModelsGiveTheSameRun) {
  auto run = [](const std::string& library) {
    return run_experiment("draco_sine_push", quiet({"sim.duration_s=2", "disturbance.start_s=0.2",
                                                    "cases.controllers=[\"phd_phd\"]",
                                                    "robot.control_model=\"" + library + "\""}))
        .summary["cases"][0];
  };
  const nlohmann::json a = run("mujoco"), b = run("dart");
  EXPECT_EQ(a["control_model"], "mujoco");
  EXPECT_EQ(b["control_model"], "dart");
  for (const char* key : {"max_torso_height_error_m", "max_com_error_m", "max_foot_slip_m", "max_foot_tilt_deg"}) {
    const double x = a["balance"][key].get<double>(), y = b["balance"][key].get<double>();
    EXPECT_NEAR(x, y, 1e-8 * std::max(1.0, std::abs(x))) << key;
    std::printf("%s: mujoco %.12g, dart %.12g\n", key, x, y);
  }
  for (const auto& [joint, e] : a["loop_energy_J"].items()) {
    EXPECT_NEAR(e.get<double>(), b["loop_energy_J"][joint].get<double>(), 1e-8) << joint;
  }
}

// Everything but the wall-clock QP timings is bit-identical between two runs of the same file.
TEST(DracoExperiment, SameFileGivesIdenticalNumbers) {
  auto strip = [](nlohmann::json s) {
    for (auto& c : s["cases"]) c["qp"].erase("solve_time_wall_clock_us");
    return s.dump();
  };
  const auto opt = quiet({"sim.duration_s=1.0", "disturbance.time_s=0.5", "cases.controllers=[\"phd_phd\"]",
                          "robot.payloads_kg=[10.0]"});
  const std::string a = strip(run_experiment("draco_hip_impulse", opt).summary);
  EXPECT_EQ(a, strip(run_experiment("draco_hip_impulse", opt).summary));
  const auto push = quiet({"sim.duration_s=1.5", "disturbance.start_s=0.2", "cases.controllers=[\"pd_mdd\"]"});
  EXPECT_EQ(strip(run_experiment("draco_sine_push", push).summary), strip(run_experiment("draco_sine_push", push).summary));
}

// The paper's Fig. 7 claim on the shipped draco_hip_impulse (PD damping matched to PHD's hip-pitch
// overshoot at the nominal inertia; the controller's model does not know the 10 kg torso payload).
TEST(DracoExperiment, HipImpulseFig7PhdOvershootsLessWithTheUnknownPayload) {
  const nlohmann::json s = run_experiment("draco_hip_impulse", quiet()).summary;
  auto get = [&](const std::string& name) -> const nlohmann::json& {
    for (const auto& c : s["cases"]) {
      if (c["name"] == name) return c;
    }
    throw std::runtime_error("no case " + name);
  };
  const auto &pd0 = get("pd_pd_p0.00kg"), &phd0 = get("phd_phd_p0.00kg");
  const auto &pd1 = get("pd_pd_p10.00kg"), &phd1 = get("phd_phd_p10.00kg");
  for (const auto* c : {&pd0, &phd0, &pd1, &phd1}) EXPECT_FALSE((*c)["fell"].get<bool>()) << (*c)["name"];
  const double h_pd0 = pd0["overshoot_hip_pitch"], h_phd0 = phd0["overshoot_hip_pitch"];
  EXPECT_GT(h_phd0, 0.05);  // there is an overshoot to compare
  EXPECT_NEAR(h_pd0, h_phd0, 0.25 * h_phd0);
  EXPECT_LT(phd1["overshoot_hip_pitch"].get<double>(), pd1["overshoot_hip_pitch"].get<double>());
  EXPECT_LT(phd1["overshoot_knee"].get<double>(), pd1["overshoot_knee"].get<double>());
}

}  // namespace
}  // namespace phd::exp

namespace phd::exp {
namespace {

// A stiff low level at a 5 ms step blows up: a SimulationError naming the case, the time and a joint.
TEST(DracoExperiment, DivergenceIsASimulationErrorNamingTimeAndJoint) {
  try {
    run_experiment("draco_stand", quiet({"sim.duration_s=2", "sim.dt_s=0.005", "cases.controllers=[\"pd_mdd\"]",
                                         "controller.pd_mdd.ll_k_Nm_per_rad=[1e5]", "wbc.output_torque_limit_Nm=1e4"}));
    ADD_FAILURE() << "no SimulationError";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("case 'pd_mdd_p0.00kg'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("joint '"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace phd::exp
