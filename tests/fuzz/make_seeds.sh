#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Writes the seed corpora of the fuzz targets from the files shipped in the tree (nothing is copied into
# the repository): bash tests/fuzz/make_seeds.sh OUT_DIR  ->  OUT_DIR/experiment_reader, OUT_DIR/urdf_loader
# Parts of one input are separated by NUL bytes (tests/fuzz/fuzz_input.h).
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
out="$1"
rm -rf "$out"
mkdir -p "$out/experiment_reader" "$out/urdf_loader"

# Experiment reader: TOML text [NUL --set string]...
exp="$out/experiment_reader"
for f in "$src"/experiments/*.toml "$src"/tests/render/assets/*.toml; do
  name="$(basename "$f" .toml)"
  cp "$f" "$exp/$name"
  case "$name" in
    rod_*) { cat "$f"; printf '\0controller.phd.beta=0.3\0sim.duration_s=2\0robot.tip_masses_kg=[0.66, 1.5]'; } > "$exp/$name-set" ;;
    draco_*) { cat "$f"; printf '\0robot.payloads_kg=[0, 5]\0sim.duration_s=1\0robot.control_model=dart'; } > "$exp/$name-set" ;;
  esac
done

# URDF loader: URDF text [NUL meshes/fuzz.obj [NUL meshes/fuzz.stl [NUL meshes/fuzz.dae]]]
urdf="$out/urdf_loader"
for f in "$src"/assets/*/*.urdf "$src"/tests/physics/data/*.urdf "$src"/tests/render/assets/*.urdf; do
  cp "$f" "$urdf/$(basename "$(dirname "$f")")-$(basename "$f" .urdf)"
done
one_link_with_meshes() {  # a rod whose tip shows the three fuzzed meshes
  cat <<'URDF'
<?xml version="1.0"?>
<robot name="fuzz_meshes">
  <link name="mount"/>
  <joint name="rod_joint" type="revolute">
    <parent link="mount"/><child link="tip"/><origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="50" velocity="30"/><dynamics damping="0.1"/>
  </joint>
  <link name="tip">
    <inertial><origin xyz="0.5 0 0"/><mass value="0.66"/>
      <inertia ixx="4.62e-4" ixy="0" ixz="0" iyy="5.28e-4" iyz="0" izz="4.62e-4"/></inertial>
    <visual><geometry><mesh filename="meshes/fuzz.obj" scale="0.001 0.001 0.001"/></geometry></visual>
    <visual><geometry><mesh filename="package://fuzz/meshes/fuzz.stl"/></geometry><material name="m"><color rgba="1 0 0 1"/></material></visual>
    <collision><geometry><mesh filename="meshes/fuzz.dae"/></geometry></collision>
  </link>
</robot>
URDF
}
{ one_link_with_meshes; printf '\0'; cat "$src/assets/draco/meshes/hip_roll.obj"; printf '\0'
  cat "$src/assets/rod/meshes/tip_weight.stl"; printf '\0'; cat "$src/tests/render/assets/marker.dae"; } > "$urdf/meshes"
