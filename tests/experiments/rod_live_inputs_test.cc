// SPDX-License-Identifier: BSD-3-Clause
// Live inputs of a rod session (rod_live_inputs.h): excitations started between two ticks, the tip mass
// per case with the state kept, the case parameters the GUI's model line reads, and the mouse spring.
#include "tests/experiments/input_error_of.h"
#include "experiments/rod_live_inputs.h"
#include "experiments/rod_session.h"

#include <gtest/gtest.h>

#include <cmath>

namespace phd::exp {
namespace {

// rod_chirp for 3 s with PD's b given (no identification), every case.
std::unique_ptr<Session> open(std::vector<std::string> more = {}) {
  RunOptions o;
  o.overrides = {"sim.duration_s=3.0", "controller.pd.b=0.5"};
  o.overrides.insert(o.overrides.end(), more.begin(), more.end());
  return open_rod_session(resolve_experiment("rod_chirp"), o);
}

constexpr int kPhd = 0, kPd = 2;  // phd_m0.66kg, phd_m4.56kg, pd_m0.66kg, pd_m4.56kg

TEST(RodLiveInputs, SineReplacesTheFileExcitationOfItsCaseFromTheNextTick) {
  const auto s = open(), file = open();
  s->step(100), file->step(100);
  s->input("sine", {{"f_hz", 2.0}, {"amplitude_Nm", 0.4}}, kPhd);
  for (int k = 0; k < 200; ++k) {
    s->step(1), file->step(1);
    EXPECT_NEAR(s->value(kPhd, "tau_chirp_Nm"), 0.4 * std::sin(2.0 * M_PI * 2.0 * k * 1e-3), 1e-9) << k;
    EXPECT_EQ(s->value(kPd, "tau_chirp_Nm"), file->value(kPd, "tau_chirp_Nm")) << "another case keeps the file's chirp";
  }
  EXPECT_NE(file->value(kPhd, "tau_chirp_Nm"), 0.0);
  s->input("stop", {}, -1);
  s->step(1);
  for (int c = 0; c < s->num_cases(); ++c) EXPECT_EQ(s->value(c, "tau_chirp_Nm"), 0.0) << c;
}

TEST(RodLiveInputs, ImpulseHasItsAreaAndStepsOfTheSetPointAddUp) {
  const auto s = open({"excitation.type=\"none\""});
  s->step(10);
  s->input("impulse", {{"impulse_Nms", 0.05}, {"width_s", 0.02}}, -1);
  double area_Nms = 0.0;
  for (int k = 0; k < 50; ++k) {
    s->step(1);
    area_Nms += s->value(kPd, "tau_chirp_Nm") * 1e-3;
  }
  EXPECT_NEAR(area_Nms, 0.05, 1e-12);
  s->input("step", {}, kPd);  // default 0.1 rad
  s->input("step", {{"step_rad", -0.3}}, kPd);
  s->step(1);
  EXPECT_NEAR(s->value(kPd, "q_des_rad"), -0.2, 1e-15);
  EXPECT_EQ(s->value(kPhd, "q_des_rad"), 0.0);
  s->reset();
  s->step(1);
  EXPECT_EQ(s->value(kPd, "q_des_rad"), 0.0) << "reset clears live inputs";
}

TEST(RodLiveInputs, BadInputIsRefusedNamingItAndChangesNothing) {
  const auto s = open({"sim.dt_s=0.004"});  // Nyquist 125 Hz
  s->step(5);
  EXPECT_NE(error_of([&] { s->input("push", {}, -1); }).find("input 'push': unknown (expected one of impulse"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("sine", {{"freq", 1.0}}, -1); }).find("unknown argument 'freq' (expected f_hz, amplitude_Nm)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s->input("sine", {{"f_hz", -1.0}}, -1); }).find("'f_hz' = -1: expected a number in [0.001, 500]"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s->input("sine", {{"f_hz", 400.0}}, -1); }).find("Nyquist"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("chirp", {{"f0_hz", 3.0}, {"f1_hz", 2.0}}, -1); }).find("above f0_hz"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("sine", {}, 4); }).find("case 4: expected -1 (every case) or 0..3"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("tip_mass", {{"tip_mass_kg", 20.0}}, 0); }).find("[0.1, 10]"), std::string::npos);
  const auto file = open({"sim.dt_s=0.004"});
  file->step(6), s->step(1);
  for (int c = 0; c < s->num_cases(); ++c) EXPECT_EQ(s->value(c, "tau_chirp_Nm"), file->value(c, "tau_chirp_Nm"));
}

TEST(RodLiveInputs, TipMassOfOneCaseChangesItsInertiaAndKeepsItsState) {
  const auto s = open(), same = open();
  s->step(700), same->step(700);
  const double J0 = s->case_parameter(kPd, "J_kgm2");
  s->input("tip_mass", {{"tip_mass_kg", 4.56}}, kPd);
  EXPECT_NEAR(s->case_parameter(kPd, "J_kgm2"), 1.1686, 1e-3);
  EXPECT_EQ(s->case_parameter(kPd, "tip_mass_kg"), 4.56);
  EXPECT_EQ(s->case_parameter(kPhd, "J_kgm2"), J0);
  s->step(1), same->step(1);
  EXPECT_EQ(s->value(kPd, "q_rad"), same->value(kPd, "q_rad")) << "the state at the change is kept";
  EXPECT_EQ(s->value(kPd, "qd_rad_s"), same->value(kPd, "qd_rad_s"));
  s->step(50), same->step(50);
  EXPECT_NE(s->value(kPd, "q_rad"), same->value(kPd, "q_rad")) << "then the heavier rod moves otherwise";
}

TEST(RodLiveInputs, CaseParametersGiveTheLawsModelDampingOnThePresentInertia) {
  const auto s = open();
  const double J = s->case_parameter(kPd, "J_kgm2");
  EXPECT_NEAR(J, 0.190, 2e-3);
  EXPECT_EQ(s->case_parameter(kPd, "b_Nms_per_rad"), 0.5);
  EXPECT_EQ(s->case_parameter(kPd, "k_Nm_per_rad"), 20.0);
  EXPECT_NEAR(s->case_parameter(kPd, "zeta_model"), 0.5 / (2.0 * std::sqrt(20.0 * J)), 1e-12);
  EXPECT_NEAR(s->case_parameter(kPhd, "zeta_model"), 0.3 / M_PI, 1e-12);
  EXPECT_TRUE(std::isnan(s->case_parameter(kPhd, "b_Nms_per_rad")));
  EXPECT_TRUE(std::isnan(s->case_parameter(kPd, "no_such")));
}

// The GUI's "Match PD to PHD" button sets PD's b = "match" while running: identified then, as a session
// opened with it identifies it.
TEST(RodLiveInputs, MatchingPdToPhdWhileRunningIdentifiesAsAtTheStart) {
  const auto s = open();
  s->step(100);
  s->set("controller.pd.b", "\"match\"");
  RunOptions o;
  o.overrides = {"sim.duration_s=3.0"};
  const auto matched = open_rod_session(resolve_experiment("rod_chirp"), o);
  EXPECT_EQ(s->case_parameter(kPd, "b_Nms_per_rad"), matched->case_parameter(kPd, "b_Nms_per_rad"));
  EXPECT_NE(s->case_parameter(kPd, "b_Nms_per_rad"), 0.5);
  s->set("controller.phd.beta", "0.2");  // a matched b is kept while running
  EXPECT_EQ(s->case_parameter(kPd, "b_Nms_per_rad"), matched->case_parameter(kPd, "b_Nms_per_rad"));
  s->step(1);
  EXPECT_EQ(s->tick(), 101);
}

TEST(RodLiveInputs, MouseSpringPullsThePickedPointTowardItsTargetUntilReleased) {
  const auto s = open({"excitation.type=\"none\""});
  ASSERT_TRUE(s->takes_link_springs());
  EXPECT_NE(error_of([&] { s->hold_link_spring(kPd, LinkSpring{.link = "no_link"}); }).find("link 'no_link'"), std::string::npos);
  LinkSpring spring{.link = "tip", .point_link_m = Eigen::Vector3d::Zero(), .target_world_m = Eigen::Vector3d::Zero(),
                    .stiffness_per_s2 = 100.0};
  s->hold_link_spring(kPd, spring);
  s->step(1);
  const Eigen::Vector3d x0 = s->link_spring(kPd)->point_world_m;
  spring.target_world_m = x0 + Eigen::Vector3d(0.0, 0.0, 0.1);
  s->hold_link_spring(kPd, spring);
  s->step(1500);
  const LinkSpringState st = *s->link_spring(kPd);
  // Spring (k J = 19 N m/rad at the tip) against the PD's 20 N m/rad: about half way, and at rest.
  EXPECT_GT(st.point_world_m.z() - x0.z(), 0.035);
  EXPECT_LT(st.point_world_m.z() - x0.z(), 0.07);
  EXPECT_GT(st.force_world_N.z(), 0.0);
  EXPECT_NE(s->value(kPd, "tau_chirp_Nm"), 0.0) << "recorded as a disturbance";
  EXPECT_EQ(s->value(kPhd, "tau_chirp_Nm"), 0.0);
  EXPECT_FALSE(s->link_spring(kPhd).has_value());
  s->hold_link_spring(kPd, std::nullopt);
  s->step(1);
  EXPECT_FALSE(s->link_spring(kPd).has_value());
  EXPECT_EQ(s->value(kPd, "tau_chirp_Nm"), 0.0);
}

TEST(RodLiveInputs, PickFindsTheTipOfTheRodUnderTheRay) {
  const auto s = open();
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  for (const auto& [link, origin] : s->link_origins(kPd))
    if (link == "tip") tip = origin;
  ASSERT_GT(tip.norm(), 0.0);
  const std::optional<LinkPick> hit = s->pick(render::Ray{tip + Eigen::Vector3d(0, 0, 1.0), -Eigen::Vector3d::UnitZ()});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->case_index, kPd);
  EXPECT_EQ(hit->link, "tip");
  EXPECT_LT(hit->distance_m, 1.0);
  EXPECT_NEAR((hit->point_world_m - tip).head<2>().norm(), 0.0, 1e-9);
  EXPECT_FALSE(s->pick(render::Ray{tip + Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::UnitZ()}));
}

}  // namespace
}  // namespace phd::exp
