// SPDX-License-Identifier: BSD-3-Clause
// The paper's rod result (Fig. 5) from the shipped default experiment, and its determinism.
#include "experiments/rod_experiment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "experiments/experiment.h"
#include "physics/errors.h"

namespace phd::exp {
namespace {

const nlohmann::json& find_case(const nlohmann::json& s, const std::string& name) {
  for (const auto& c : s["cases"]) {
    if (c["name"] == name) return c;
  }
  throw std::runtime_error("no case " + name);
}

RunOptions quiet_no_outputs(std::vector<std::string> overrides = {}) {
  RunOptions o;
  o.progress = false;
  o.write_outputs = false;
  o.jobs = 1;
  o.overrides = std::move(overrides);
  return o;
}

void expect_paper_result(const nlohmann::json& s) {
  const auto &phd1 = find_case(s, "phd_m0.66kg"), &phd2 = find_case(s, "phd_m4.56kg");
  const auto &pd1 = find_case(s, "pd_m0.66kg"), &pd2 = find_case(s, "pd_m4.56kg");
  const double J1 = phd1["inertia_kgm2"], J2 = phd2["inertia_kgm2"];
  const double beta = phd1["law"]["beta"];
  // PHD keeps its damping ratio when the inertia changes 6x...
  const double phd_ratio = phd2["zeta_frf"].get<double>() / phd1["zeta_frf"].get<double>();
  EXPECT_GE(phd_ratio, 0.9);
  EXPECT_LE(phd_ratio, 1.1);
  // ...PD's falls as sqrt(J1/J2).
  const double pd_ratio = pd2["zeta_frf"].get<double>() / pd1["zeta_frf"].get<double>();
  EXPECT_NEAR(pd_ratio, std::sqrt(J1 / J2), 0.05 * std::sqrt(J1 / J2));
  for (const auto* c : {&phd1, &phd2}) EXPECT_NEAR((*c)["zeta_frf"].get<double>(), beta / M_PI, 0.15 * beta / M_PI);
  for (const auto* c : {&phd1, &phd2, &pd1, &pd2}) {
    const double zf = (*c)["zeta_frf"], zl = (*c)["zeta_loop"];
    EXPECT_NEAR(zl, zf, 0.15 * zf) << (*c)["name"];
    // The fit identifies the true inertia about the joint.
    EXPECT_NEAR((*c)["fit"]["J"].get<double>(), (*c)["inertia_kgm2"].get<double>(),
                0.03 * (*c)["inertia_kgm2"].get<double>());
  }
  // PD synced to PHD at the first mass (magnitude matched over the whole band, not zeta itself, and PHD's
  // curve is not exactly a PD's): close damping ratios there.
  EXPECT_NEAR(pd1["zeta_frf"].get<double>(), phd1["zeta_frf"].get<double>(), 0.1 * phd1["zeta_frf"].get<double>());
}

TEST(RodExperiment, DefaultRodChirpReproducesThePaper) {
  expect_paper_result(run_experiment("rod_chirp", quiet_no_outputs()).summary);
}

TEST(RodExperiment, Rk4ReferenceReachesTheSameConclusion) {
  expect_paper_result(run_experiment("rod_chirp", quiet_no_outputs({"sim.engine=rk4"})).summary);
}

TEST(RodExperiment, SameFileAndSeedGiveIdenticalNumbers) {
  const auto opt = quiet_no_outputs({"sim.duration_s=20", "sensor.q_noise_rad=1e-4", "sensor.qd_noise_rad_s=1e-3"});
  const std::string a = run_experiment("rod_chirp", opt).summary.dump();
  const std::string b = run_experiment("rod_chirp", opt).summary.dump();
  EXPECT_EQ(a, b);
  RunOptions threads = opt;  // cases on several threads: the same numbers, bit for bit
  threads.jobs = 4;
  EXPECT_EQ(run_experiment("rod_chirp", threads).summary.dump(), a);
  RunOptions other = opt;
  other.seed = 99;
  EXPECT_NE(run_experiment("rod_chirp", other).summary.dump(), a);  // the seed does reach the noise
}

TEST(RodExperiment, BadValuesAreInputErrors) {
  for (const char* bad : {"robot.tip_masses_kg=[0.66, -1.0]", "controller.phd.d=-0.1", "controller.phd.beta=1.2",
                                 "controller.pd.b=\"fast\"", "sim.engine=\"ode\"", "controller.phd.betta=0.3"}) {
    EXPECT_THROW(run_experiment("rod_chirp", quiet_no_outputs({bad})), InputError) << bad;
  }
}

// Switching a variant with --set keeps the shipped file valid; what cannot work is still refused.
TEST(RodExperiment, SwitchingTypesWithSetKeepsTheFileValid) {
  EXPECT_NO_THROW(run_experiment("rod_chirp", quiet_no_outputs({"excitation.type=\"none\"", "sim.duration_s=1",
                                                                "cases.controllers=[\"phd\"]"})));
  EXPECT_NO_THROW(run_experiment("rod_step", quiet_no_outputs({"reference.type=\"constant\"", "sim.duration_s=1"})));
  EXPECT_THROW(run_experiment("rod_chirp", quiet_no_outputs({"cases.controllers=[\"pd\"]"})), InputError);
  EXPECT_THROW(run_experiment("rod_chirp", quiet_no_outputs({"excitation.type=\"none\""})), InputError);
  // A chirp run too short for its FRF band is bad input, not an internal error.
  EXPECT_THROW(run_experiment("rod_chirp", quiet_no_outputs({"sim.duration_s=1"})), InputError);
}

TEST(RodExperiment, DivergenceIsASimulationErrorNamingTimeAndJoint) {
  try {
    run_experiment("rod_chirp", quiet_no_outputs({"controller.phd.k=1e8", "sim.duration_s=5"}));
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("rod_joint"), std::string::npos) << msg;
    EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace phd::exp
