<?xml version="1.0"?>
<!-- PHD Lab 1-DoF rod rig (our own design).
     A fixed pedestal ("mount") carries a motor whose axis is y; the rod points along +x at q = 0
     (horizontal, so gravity loads the joint fully) and carries a tip weight at 0.5 m.
     q > 0 lowers the tip. The experiment sets the tip mass (the paper uses 0.66 kg and 4.56 kg);
     the tip inertia is scaled with it. Inertia about the joint: 0.0250 (rod) + m_tip*0.25 + I_tip,yy. -->
<robot name="rod_rig">
  <material name="steel"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="anodised"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="weight"><color rgba="0.85 0.45 0.10 1"/></material>

  <link name="mount">
    <visual>
      <geometry><mesh filename="meshes/mount.obj"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.18"/>
      <geometry><box size="0.12 0.12 0.30"/></geometry>
    </collision>
  </link>

  <joint name="rod_joint" type="revolute">
    <parent link="mount"/>
    <child link="rod"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="30"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <!-- Aluminium tube, 0.5 m, 0.3 kg: I about its centre m L^2 / 12 = 0.00625 kg m^2. -->
  <link name="rod">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="0.00625" iyz="0" izz="0.00625"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.5"/></geometry>
      <material name="anodised"/>
    </visual>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.5"/></geometry>
    </collision>
  </link>

  <joint name="tip_mount" type="fixed">
    <parent link="rod"/>
    <child link="tip"/>
    <origin xyz="0.5 0 0"/>
  </joint>

  <!-- Steel disc r = 0.04 m, 0.06 m thick, axis y: Iyy = m r^2 / 2, Ixx = Izz = m (3 r^2 + h^2) / 12. -->
  <link name="tip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.66"/>
      <inertia ixx="4.62e-4" ixy="0" ixz="0" iyy="5.28e-4" iyz="0" izz="4.62e-4"/>
    </inertial>
    <visual>
      <geometry><mesh filename="meshes/tip_weight.stl"/></geometry>
      <material name="weight"/>
    </visual>
    <collision>
      <geometry><mesh filename="meshes/tip_weight.stl"/></geometry>
    </collision>
  </link>
</robot>
