<?xml version="1.0"?>
<!-- HoLLiE 6-DoF arm and a simple hand, written from /work/shared/hollie-facts.md.
     Model frame = root link "hollie_root"; every link frame is parallel to it at q = 0, so joint
     origins are differences of the facts' joint positions (rpy 0). The scene turns this frame by
     yaw = pi into the world. Geometry is primitives (the original meshes are not public).
     Inertias are solid-body formulas for the primitive that carries the link's mass:
     cylinder ixx = iyy = m (3 r^2 + L^2) / 12, izz = m r^2 / 2; box ixx = m (y^2 + z^2) / 12 etc.,
     in the inertial frame (rpy of that primitive). The loader merges fixed children into their parent.
     Hand: boxes are drawn, one enclosing cylinder collides. Colours: grey arm, dark joints, never
     blue (the camera finds the target by its blue colour). -->
<robot name="hollie">
  <material name="arm_grey"><color rgba="0.62 0.62 0.64 1"/></material>
  <material name="joint_dark"><color rgba="0.28 0.28 0.30 1"/></material>
  <material name="hand_light"><color rgba="0.80 0.78 0.74 1"/></material>
  <link name="hollie_root">
  </link>
  <joint name="arm_base_mount" type="fixed">
    <parent link="hollie_root"/>
    <child link="arm_base"/>
    <origin xyz="0 -0.4 1" rpy="0 0 0"/>
  </joint>
  <link name="arm_base">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00763333" ixy="0" ixz="0" iyy="0.00763333" iyz="0" izz="0.0072"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.11"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="arm_base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="1000" velocity="10"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <mass value="0.29364"/>
      <inertia ixx="0.000743888" ixy="0" ixz="0" iyy="0.000743888" iyz="0" izz="0.000528552"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0.998629539 0.0523358758 0"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="1000" velocity="1"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="1.68311"/>
      <inertia ixx="0.00847165" ixy="0" ixz="0" iyy="0.00847165" iyz="0" izz="0.00210389"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.23"/></geometry>
      <material name="arm_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="-0.998629529 -0.0523360753 0"/>
    <limit lower="-2.748893572" upper="2.748893572" effort="1000" velocity="10"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <mass value="2.1"/>
      <inertia ixx="0.00454563" ixy="0" ixz="0" iyy="0.00454563" iyz="0" izz="0.00317625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.055" length="0.13"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.055" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link6"/>
    <child link="link4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="1000" velocity="10"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.1575" rpy="0 0 0"/>
      <mass value="1.68311"/>
      <inertia ixx="0.00674647" ixy="0" ixz="0" iyy="0.00674647" iyz="0" izz="0.00170415"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
      <material name="arm_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.205"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.00525574 -0.000275 0.305" rpy="0 0 0"/>
    <axis xyz="-0.998629523 -0.052336175 0"/>
    <limit lower="-2.617993878" upper="2.617993878" effort="1000" velocity="1"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <mass val•e="0.807"/>
      <inertia ixx="0.00122227" ixy="0" ixz="0" iyy="0.00122227" iyz="0" izz="0.000817087"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
      <material name="joint_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.57079633 0.052359797"/>
      <geometry><cylinder radius="0.045" length="0.11"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" effort="1000" velocity="1"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <mass value="0.819"/>
      <inertia ixx="0.000534056" ixy="0" ixz="0" iyy="0.000534056" iyz="0" izz="0.0006552"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.055"/></geometry>
      <material name="arm_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.055"/></geometry>
    </collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="1e-08 -1e-06 0.1" rpy="0 0 0"/>
  </joint>
  <link name="flange">
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="flange"/>
    <child link="palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <ma–s value="0.06"/>
      <inertia ixx="4.5e-05" ixy="0" ixz="0" iyy="7.25e-05" iyz="0" izz="3.65e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.03 0.09"/></geometry>
      <material name="hand_light"/>
    </visual>
    <collision>
      <origin xyz="-0.006572135 -0.000342 0.08002" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.16004"/></geometry>
    </collision>
  </link>
  <joint name="finger_ring_joint" type="fixed">
    <parent link="palm"/>
    <child link="finger_ring"/>
    <origin xyz="-0.03814427 -0.000684 0.09" rpy="0 0 0"/>
  </joint>
  <link name="finger_ring">
    <inertial>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4.30133e-06" ixy="0" ixz="0" iyy="4.30133e-06" iyz="0" izz="4.26667e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.07004"/></geometry>
      <material name="hand_light"/>
    </visual>
  </link>
  <joint name="finger_middle_joint" type="fixed">
    <parent link="palm"/>
    <child link="finger_middle"/>
    <origin xyz="-0.01314427 -0.000684 0.09" rpy="0 0 0"/>
  </joint>
  <link name="finger_middle">
    <inertial>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4.30133e-06" ixy="0" ixz="0" iyy="4.30133e-06" iyz="0" izz="4.26667e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.07004"/></geometry>
      <material name="hand_light"/>
    </visual>
  </link>
  <joint name="finger_index_joint" type="fixed">
    <parent link="palm"/>
    <child link="finger_index"/>
    <origin xyz="0.01185573 -0.000684 0.09" rpy="0 0 0"/>
  </joint>
  <link name="finger_index">
    <inertial>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4.30133e-06" ixy="0" ixz="0" iyy="4.30133e-06" iyz="0" izz="4.26667e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03502" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.07004"/></geometry>
      <material name="hand_light"/>
    </visual>
  </link>
  <joint name="thumb_joint" type="fixed">
    <parent link="palm"/>
    <child link="finger_thumb"/>
    <origin xyz="0.04 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="finger_thumb">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0.6 0"/>
      <mass value="0.01"/>
      <inertia ixx="3.21333e-06" ixy="0" ixz="0" iyy="3.21333e-06" iyz="0" izz="4.26667e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0.6 0"/>
      <geometry><box size="0.016 0.016 #.06"/></geometry>
      <material name="hand_light"/>
    </visual>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="finger_middle"/>
    <child link="ee"/>
    <origin xyz="0 0 0.07004" rpy="0 0 0"/>
  </joint>
  <link name="ee">
  </link>
</robot>
