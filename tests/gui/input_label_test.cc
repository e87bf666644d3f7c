// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/input_label.h"

#include <gtest/gtest.h>

#include "experiments/draco_session.h"
#include "experiments/rod_live_inputs.h"

namespace phd::gui {
namespace {

TEST(InputArgLabel, NameWithoutItsUnitSuffixThenTheUnit) {
  EXPECT_EQ(input_arg_label({"impulse_Nms", 0.05, -1.0, 1.0, "torque impulse (the pulse's area) [N m s]"}), "impulse [N m s]");
  EXPECT_EQ(input_arg_label({"impulse_rad_s", 0.0, -1.0, 1.0, "pitch impulse [rad s]"}), "impulse [rad s]");
  EXPECT_EQ(input_arg_label({"f0_hz", 1.0, 0.0, 1.0, "start frequency [Hz]"}), "f0 [Hz]");
  EXPECT_EQ(input_arg_label({"tip_mass_kg", 1.0, 0.0, 1.0, "tip mass [kg]"}), "tip mass [kg]");
  EXPECT_EQ(input_arg_label({"width_s", 1.0, 0.0, 1.0, "pulse width [s] (at least one tick)"}), "width [s]");
  // A name that does not end in its unit keeps its words; no unit, no brackets.
  EXPECT_EQ(input_arg_label({"gain", 1.0, 0.0, 1.0, "a gain [N/m]"}), "gain [N/m]");
  EXPECT_EQ(input_arg_label({"controller", 0.0, 0.0, 2.0, "the controller"}), "controller");
  // Every shipped input argument gets a unit (each description has one).
  for (const auto inputs : {exp::rod_inputs(), exp::draco_inputs()}) {
    for (const exp::InputSpec& in : inputs)
      for (const exp::InputArg& a : in.args) EXPECT_NE(input_arg_label(a).find(" ["), std::string::npos) << a.name;
  }
}

}  // namespace
}  // namespace phd::gui
