<?xml version="1.0"?>
<!-- A rod rig whose tip visual is a file in a format assimp does not know: loading must fail with exit 2. -->
<robot name="bad_mesh">
  <link name="mount"/>
  <joint name="rod_joint" type="revolute">
    <parent link="mount"/><child link="rod"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="50" velocity="30"/>
  </joint>
  <link name="rod">
    <inertial><origin xyz="0.25 0 0"/><mass value="0.3"/>
      <inertia ixx="1.5e-5" ixy="0" ixz="0" iyy="0.00625" iyz="0" izz="0.00625"/></inertial>
  </link>
  <joint name="tip_mount" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
  <link name="tip">
    <inertial><mass value="0.66"/><inertia ixx="4.62e-4" ixy="0" ixz="0" iyy="5.28e-4" iyz="0" izz="4.62e-4"/></inertial>
    <visual><geometry><mesh filename="not_a_mesh.xyz"/></geometry></visual>
  </link>
</robot>
