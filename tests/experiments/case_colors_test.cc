// SPDX-License-Identifier: BSD-3-Clause
// Case colours across kinds: a controller's colour follows its law, not its place in the file.
#include <gtest/gtest.h>

#include "experiments/session.h"

namespace phd {
namespace {

// rod_chirp lists phd before pd, draco_stand pd_pd, phd_phd, pd_mdd: PHD is blue in both, PD red and
// mass-dependent damping green, in the sessions the GUI draws and so in the runs' figures (same colours).
TEST(CaseColors, PhdIsBluePdRedAndMassDependentGreenInEveryKind) {
  exp::RunOptions opt;
  int checked = 0;
  for (const char* name : {"rod_chirp", "draco_stand"}) {
    const auto s = exp::open_session(name, opt);
    for (int c = 0; c < s->num_cases(); ++c) {
      const std::string& n = s->case_name(c);
      const Eigen::Vector4d rgba = s->case_rgba(c);
      const double r = rgba.x(), g = rgba.y(), b = rgba.z();
      if (n.rfind("phd", 0) == 0) {
        EXPECT_TRUE(b > r && b > g) << name << " " << n << ": blue";
      } else if (n.rfind("pd_mdd", 0) == 0) {
        EXPECT_TRUE(g > r && g > b) << name << " " << n << ": green";
      } else {
        EXPECT_TRUE(r > g && r > b) << name << " " << n << ": red";
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4 + 3);
}

}  // namespace
}  // namespace phd
