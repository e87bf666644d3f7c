// SPDX-License-Identifier: BSD-3-Clause
// Live inputs of a DRACO session (draco_inputs()): a push impulse and a sine push through the COM, the
// Fig. 7 hip-pitch impulse, the torso payload per case; recorded in the disturbance channels.
#include "tests/experiments/input_error_of.h"
#include "experiments/draco_session.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace phd::exp {
namespace {

std::unique_ptr<Session> open_stand() {
  RunOptions o;
  o.progress = false;
  o.overrides = {"cases.controllers=[\"phd_phd\"]", "sim.duration_s=2"};
  return open_draco_session("draco_stand", o);
}

TEST(DracoLiveInputs, PushesAndTheHipImpulseEnterTheDisturbanceChannels) {
  const auto s = open_stand();
  const double dt = s->dt_s();
  s->step(50);
  s->input("push", {{"impulse_Ns", -20.0}, {"width_s", 0.1}}, -1);
  s->input("hip_impulse", {}, 0);  // 0.005 rad s over 0.05 s: 0.1 rad
  double area_Ns = 0.0;
  for (int k = 0; k < 150; ++k) {
    s->step(1);
    area_Ns += s->value(0, "push_force_z_N") * dt;
    if (k < 50) EXPECT_NEAR(s->value(0, "torso_pitch_ref_rad"), 0.1, 1e-12) << k;
    else EXPECT_EQ(s->value(0, "torso_pitch_ref_rad"), 0.0) << k;
  }
  EXPECT_NEAR(area_Ns, -20.0, 1e-9);
  s->input("sine_push", {{"amplitude_N", 40.0}, {"f_hz", 2.0}}, 0);
  for (int k = 0; k < 100; ++k) {
    s->step(1);
    EXPECT_NEAR(s->value(0, "push_force_z_N"), 40.0 * std::sin(2.0 * M_PI * 2.0 * k * dt), 1e-9) << k;
  }
  s->input("push_off", {}, -1);
  s->step(1);
  EXPECT_EQ(s->value(0, "push_force_z_N"), 0.0);
  EXPECT_EQ(s->value(0, "fell"), 0.0);
}

TEST(DracoLiveInputs, PayloadPerCaseIsKeptAcrossLiveKeysAndBadInputIsRefused) {
  const auto s = open_stand();
  s->step(20);
  EXPECT_EQ(s->case_parameter(0, "payload_kg"), 0.0);
  s->input("payload", {{"payload_kg", 10.0}}, 0);
  EXPECT_EQ(s->case_parameter(0, "payload_kg"), 10.0);
  s->set("fall.torso_tilt_deg", "40");
  EXPECT_EQ(s->case_parameter(0, "payload_kg"), 10.0) << "a live key keeps the live payload";
  s->step(5);
  EXPECT_NE(error_of([&] { s->input("payload", {{"payload_kg", 80.0}}, 0); }).find("[0, 50]"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("kick", {}, 0); }).find("input 'kick': unknown (expected one of push"), std::string::npos);
  EXPECT_NE(error_of([&] { s->input("push", {}, 3); }).find("case 3"), std::string::npos);
  s->reset();
  EXPECT_EQ(s->case_parameter(0, "payload_kg"), 0.0) << "reset: the file's payloads";
}

// The controller of one case switched live to another of the file's (a per-case choice): its laws from
// the next tick, the state kept; reset gives the file's back.
TEST(DracoLiveInputs, ControllerPerCaseSwitchesToAnotherOfTheFile) {
  RunOptions o;
  o.progress = false;
  o.overrides = {"cases.controllers=[\"phd_phd\", \"pd_pd\"]", "sim.duration_s=2"};
  const auto s = open_draco_session("draco_stand", o), same = open_draco_session("draco_stand", o);
  const auto inputs = s->inputs();
  const auto it = std::find_if(inputs.begin(), inputs.end(), [](const InputSpec& i) { return i.name == "controller"; });
  ASSERT_NE(it, inputs.end());
  EXPECT_EQ(it->choices, (std::vector<std::string>{"phd_phd", "pd_pd"}));
  EXPECT_EQ(s->case_parameter(1, "controller"), 1.0);
  s->step(100), same->step(100);
  s->input("controller", {{"controller", 0.0}}, 1);
  EXPECT_EQ(s->case_parameter(1, "controller"), 0.0);
  EXPECT_NE(error_of([&] { s->input("controller", {{"controller", 0.5}}, 1); }).find("expected the index of one of 0 phd_phd, 1 pd_pd"),
            std::string::npos);
  s->step(1), same->step(1);
  EXPECT_EQ(s->value(1, "torso_pitch_ref_rad"), same->value(1, "torso_pitch_ref_rad"));
  s->step(200), same->step(200);
  EXPECT_NE(s->value(1, "l_hip_pitch_tau_ll_Nm"), same->value(1, "l_hip_pitch_tau_ll_Nm")) << "another law";
  EXPECT_EQ(s->value(0, "l_hip_pitch_tau_ll_Nm"), same->value(0, "l_hip_pitch_tau_ll_Nm")) << "the other case untouched";
  EXPECT_EQ(s->value(1, "fell"), 0.0);
  s->reset();
  EXPECT_EQ(s->case_parameter(1, "controller"), 1.0);
}

Eigen::Vector3d origin_of(const Session& s, int c, const std::string& link) {
  for (const auto& [name, origin] : s.link_origins(c))
    if (name == link) return origin;
  ADD_FAILURE() << "no link " << link;
  return Eigen::Vector3d::Zero();
}

// The mouse spring on the torso (scene coordinates; the second robot stands 1 m to the side of the
// first) pulls it toward the target; the release lets go; a ray from above picks the torso.
TEST(DracoLiveInputs, MouseSpringPullsTheTorsoInSceneCoordinates) {
  RunOptions o;
  o.progress = false;
  o.overrides = {"cases.controllers=[\"phd_phd\", \"pd_pd\"]", "sim.duration_s=2"};
  const auto s = open_draco_session("draco_stand", o), still = open_draco_session("draco_stand", o);
  ASSERT_TRUE(s->takes_link_springs());
  s->step(100), still->step(100);
  const Eigen::Vector3d x0 = origin_of(*s, 1, "torso");
  const auto hit = s->pick(render::Ray{x0 + Eigen::Vector3d(0, 0, 2.0), -Eigen::Vector3d::UnitZ()});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->case_index, 1);
  s->hold_link_spring(1, LinkSpring{.link = "torso", .point_link_m = Eigen::Vector3d::Zero(),
                                    .target_world_m = x0 + Eigen::Vector3d(0.0, 0.08, 0.0), .stiffness_per_s2 = 100.0});
  s->step(300), still->step(300);
  const LinkSpringState st = *s->link_spring(1);
  EXPECT_NEAR((st.target_world_m - x0).y(), 0.08, 1e-12);
  const double moved_m = origin_of(*s, 1, "torso").y() - origin_of(*still, 1, "torso").y();
  EXPECT_GT(moved_m, 0.01) << "pulled sideways";
  EXPECT_GT(st.force_world_N.y(), 0.0);
  // Recorded as a disturbance channel of the case (the force of the latest tick), not of the other.
  EXPECT_EQ(s->value(1, "perturb_force_y_N"), st.force_world_N.y());
  EXPECT_EQ(s->value(1, "perturb_force_z_N"), st.force_world_N.z());
  EXPECT_EQ(s->value(0, "perturb_force_y_N"), 0.0);
  EXPECT_NEAR(origin_of(*s, 0, "torso").y(), origin_of(*still, 0, "torso").y(), 1e-9) << "the other robot is left alone";
  s->hold_link_spring(1, std::nullopt);
  EXPECT_FALSE(s->link_spring(1).has_value());
  s->step(1);
  EXPECT_EQ(s->value(1, "perturb_force_y_N"), 0.0);
  EXPECT_NE(error_of([&] { s->hold_link_spring(0, LinkSpring{.link = "wing"}); }).find("link 'wing'"), std::string::npos);
}

}  // namespace
}  // namespace phd::exp
