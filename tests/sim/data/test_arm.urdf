<?xml version="1.0"?>
<!-- A small generic arm for the loader tests: rotated origins, a fixed bracket between the
     two moving links (merged into link1 by the loader), a continuous joint, a tool frame. -->
<robot name="test_arm">
  <material name="red"><color rgba="0.9 0.1 0.1 1"/></material>
  <link name="base">
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0.3"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1.0" upper="1.2" effort="50" velocity="2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.03" length="0.2"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="bracket_joint" type="fixed">
    <parent link="link1"/><child link="bracket"/>
    <origin xyz="0.1 0 0.05" rpy="0.2 0 0"/>
  </joint>
  <link name="bracket">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.1"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="j2" type="continuous">
    <parent link="bracket"/><child link="link2"/>
    <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.25"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/><child link="tip"/>
    <origin xyz="0.25 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
