<?xml version="1.0"?>
<!-- Test chain: revolute with an off-diagonal inertia, a fixed link, a prismatic joint, a continuous joint. -->
<robot name="chain3">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.0 0.2" rpy="0.3 -0.2 0.5"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.15 0.02 -0.01" rpy="0.1 0.2 0.3"/><mass value="1.2"/>
      <inertia ixx="0.012" ixy="0.001" ixz="-0.002" iyy="0.010" iyz="0.0005" izz="0.008"/></inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.02" length="0.3"/></geometry></visual>
  </link>
  <joint name="f1" type="fixed">
    <parent link="l1"/><child link="l1_tool"/><origin xyz="0.3 0 0" rpy="0 0 0.7"/>
  </joint>
  <link name="l1_tool">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.4"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/></inertial>
    <visual><geometry><sphere radius="0.03"/></geometry></visual>
  </link>
  <joint name="p2" type="prismatic">
    <parent link="l1_tool"/><child link="l2"/>
    <origin xyz="0.05 0 0" rpy="0 0.4 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="c3" type="continuous">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0.08 0.01 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial>
  </link>
</robot>
