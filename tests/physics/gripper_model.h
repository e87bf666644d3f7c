// SPDX-License-Identifier: BSD-3-Clause
// A two-jaw gripper for the hand of byo_models.h's arm6_urdf (its `extra`), generated here: jaw_joint
// (revolute about y) moves; jaw_tip_joint, a child of the first jaw, follows it with multiplier -1 (the
// tip kept parallel: a chain, so the coupling terms of the mass matrix enter); jaw2_joint, the second jaw
// beside it, follows with multiplier -0.8 and offset 0.1 rad. Each piece is a box.
#pragma once

#include <string>

#include "tests/physics/byo_models.h"

namespace phd::test::byo {

inline std::string gripper() {
  return R"(  <joint name="jaw_joint" type="revolute"><parent link="hand"/><child link="jaw1"/><origin xyz="0.03 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
  <link name="jaw1">)" + box_inertial(0.05, 0.01, 0.02, 0.06, "0 0 0.03") +
         R"(<visual><origin xyz="0 0 0.03"/><geometry><box size="0.01 0.02 0.06"/></geometry></visual></link>
  <joint name="jaw_tip_joint" type="revolute"><parent link="jaw1"/><child link="jaw1_tip"/><origin xyz="0 0 0.06"/>
    <axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="5" velocity="2"/><mimic joint="jaw_joint" multiplier="-1"/></joint>
  <link name="jaw1_tip">)" + box_inertial(0.02, 0.01, 0.02, 0.03, "0.005 0 0.015") +
         R"(<visual><origin xyz="0.005 0 0.015"/><geometry><box size="0.01 0.02 0.03"/></geometry></visual></link>
  <joint name="jaw2_joint" type="revolute"><parent link="hand"/><child link="jaw2"/><origin xyz="-0.03 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="5" velocity="2"/>
    <mimic joint="jaw_joint" multiplier="-0.8" offset="0.1"/></joint>
  <link name="jaw2">)" + box_inertial(0.04, 0.01, 0.02, 0.06, "0 0 0.03") +
         R"(<visual><origin xyz="0 0 0.03"/><geometry><box size="0.01 0.02 0.06"/></geometry></visual></link>
)";
}

}  // namespace phd::test::byo
