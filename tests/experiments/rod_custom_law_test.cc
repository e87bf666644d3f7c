// SPDX-License-Identifier: BSD-3-Clause
// A rod session case can run a law of the caller's own (the Python module's set_law): the same law
// written by hand gives the built-in law's run bit for bit; it stays through reset() and set(); bad
// cases and non-rod sessions are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "controllers/impedance.h"
#include "experiments/rod_session.h"
#include "physics/errors.h"
#include "tests/experiments/input_error_of.h"

namespace phd::exp {
namespace {

const std::vector<std::string> kPd = {"sim.duration_s=3.0", "cases.controllers=[\"pd\"]", "controller.pd.b=0.4",
                                      "robot.tip_masses_kg=[0.66]"};

std::unique_ptr<Session> open(const std::vector<std::string>& overrides) {
  RunOptions o;
  o.overrides = overrides;
  return open_session("rod_chirp", o);
}

std::size_t channel(const Session& s, const std::string& name) {
  for (std::size_t i = 0; i < s.channels().size(); ++i) {
    if (s.channels()[i] == name) return i;
  }
  throw std::out_of_range(name);
}

TEST(RodCustomLaw, TheBuiltInLawWrittenByHandGivesTheSameRunBitForBit) {
  const auto builtin = open(kPd), mine = open(kPd);
  int calls = 0;
  const ctrl::PdParams pd{20.0, 0.4};
  set_rod_custom_law(*mine, 0, [&](double dq, double dqd, double) {
    ++calls;
    return ctrl::pd_torque(pd, dq, dqd).total_Nm();
  });
  const std::size_t spring = channel(*mine, "tau_spring_Nm"), damping = channel(*mine, "tau_damping_Nm");
  while (!builtin->done()) {
    builtin->step(1);
    mine->step(1);
    for (std::size_t j = 0; j < builtin->channels().size(); ++j) {
      if (j == spring || j == damping) {
        EXPECT_TRUE(std::isnan(mine->sample(0)[j]));  // a law of one's own does not split its torque
      } else {
        ASSERT_EQ(builtin->sample(0)[j], mine->sample(0)[j]) << builtin->channels()[j] << " at tick " << builtin->tick();
      }
    }
  }
  EXPECT_EQ(calls, 3000);
}

TEST(RodCustomLaw, KeptThroughResetAndSetAndRemovedByAnEmptyFunction) {
  const auto s = open(kPd);
  const std::size_t tau = channel(*s, "tau_controller_Nm");
  set_rod_custom_law(*s, 0, [](double, double, double t) { return 1.0 + t; });
  s->step(2);
  EXPECT_EQ(s->sample(0)[tau], 1.001);  // the law sees the tick's time
  s->reset();
  s->set("controller.pd.k", "30.0");  // at t = 0 the cases are rebuilt
  s->step(1);
  EXPECT_EQ(s->sample(0)[tau], 1.0);
  s->set("controller.pd.b", "0.5");  // while running
  s->step(1);
  EXPECT_EQ(s->sample(0)[tau], 1.001);
  set_rod_custom_law(*s, 0, {});
  s->step(1);
  EXPECT_FALSE(std::isnan(s->sample(0)[channel(*s, "tau_spring_Nm")]));
}

TEST(RodCustomLaw, WhatTheLawThrowsLeavesTheTickUndone) {
  const auto s = open(kPd);
  s->step(5);
  set_rod_custom_law(*s, 0, [](double, double, double) -> double { throw std::runtime_error("my law"); });
  EXPECT_THROW(s->step(1), std::runtime_error);
  EXPECT_EQ(s->tick(), 5);
}

TEST(RodCustomLaw, BadCasesAndOtherKindsAreRefused) {
  const auto s = open(kPd);
  EXPECT_NE(error_of([&] { set_rod_custom_law(*s, 1, {}); }).find("no such case"), std::string::npos);
  EXPECT_NE(error_of([&] { set_rod_custom_law(*s, -1, {}); }).find("no such case"), std::string::npos);
  RunOptions o;
  o.overrides = {"sim.duration_s=0.1"};
  const auto draco = open_session("draco_stand", o);
  EXPECT_NE(error_of([&] { set_rod_custom_law(*draco, 0, {}); }).find("rod session"), std::string::npos);
}

}  // namespace
}  // namespace phd::exp
