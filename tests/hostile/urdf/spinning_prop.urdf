<?xml version="1.0"?>
<!-- spinning_prop.urdf: config/rig/x500.urdf with prop_3 on a continuous joint (tests/test_vehicle_urdf.c) -->
<robot name="x500">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00082875" ixy="0" ixz="0" iyy="0.00082875" iyz="0" izz="0.00147"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.14 0.14 0.05"/></geometry>
    </collision>
  </link>
  <link name="arm_0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="1.12e-06" ixy="0" ixz="0" iyy="9.506e-05" iyz="0" izz="9.506e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.008" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="base_to_arm_0" type="fixed">
    <parent link="base_link"/><child link="arm_0"/>
    <origin xyz="0.11313708498984762 0.11313708498984759 0" rpy="0 0 0.78539816339744828"/>
  </joint>
  <link name="motor_0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="9.3e-06" ixy="0" ixz="0" iyy="9.3e-06" iyz="0" izz="7.35e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.014" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="arm_0_to_motor_0" type="fixed">
    <parent link="arm_0"/><child link="motor_0"/>
    <origin xyz="0.09 0 0.023" rpy="0 0 0"/>
  </joint>
  <link name="prop_0">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.127" length="0.01"/></geometry>
    </collision>
  </link>
  <joint name="motor_0_to_prop_0" type="fixed">
    <parent link="motor_0"/><child link="prop_0"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="arm_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="1.12e-06" ixy="0" ixz="0" iyy="9.506e-05" iyz="0" izz="9.506e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.008" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="base_to_arm_1" type="fixed">
    <parent link="base_link"/><child link="arm_1"/>
    <origin xyz="-0.11313708498984759 0.11313708498984762 0" rpy="0 0 2.3561944901923448"/>
  </joint>
  <link name="motor_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="9.3e-06" ixy="0" ixz="0" iyy="9.3e-06" iyz="0" izz="7.35e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.014" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="arm_1_to_motor_1" type="fixed">
    <parent link="arm_1"/><child link="motor_1"/>
    <origin xyz="0.09 0 0.023" rpy="0 0 0"/>
  </joint>
  <link name="prop_1">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.127" length="0.01"/></geometry>
    </collision>
  </link>
  <joint name="motor_1_to_prop_1" type="fixed">
    <parent link="motor_1"/><child link="prop_1"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="arm_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="1.12e-06" ixy="0" ixz="0" iyy="9.506e-05" iyz="0" izz="9.506e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.008" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="base_to_arm_2" type="fixed">
    <parent link="base_link"/><child link="arm_2"/>
    <origin xyz="-0.11313708498984763 -0.11313708498984759 0" rpy="0 0 3.9269908169872414"/>
  </joint>
  <link name="motor_2">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="9.3e-06" ixy="0" ixz="0" iyy="9.3e-06" iyz="0" izz="7.35e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.014" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="arm_2_to_motor_2" type="fixed">
    <parent link="arm_2"/><child link="motor_2"/>
    <origin xyz="0.09 0 0.023" rpy="0 0 0"/>
  </joint>
  <link name="prop_2">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.127" length="0.01"/></geometry>
    </collision>
  </link>
  <joint name="motor_2_to_prop_2" type="fixed">
    <parent link="motor_2"/><child link="prop_2"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="arm_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.035"/>
      <inertia ixx="1.12e-06" ixy="0" ixz="0" iyy="9.506e-05" iyz="0" izz="9.506e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.008" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="base_to_arm_3" type="fixed">
    <parent link="base_link"/><child link="arm_3"/>
    <origin xyz="0.11313708498984758 -0.11313708498984763 0" rpy="0 0 5.497787143782138"/>
  </joint>
  <link name="motor_3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="9.3e-06" ixy="0" ixz="0" iyy="9.3e-06" iyz="0" izz="7.35e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.014" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="arm_3_to_motor_3" type="fixed">
    <parent link="arm_3"/><child link="motor_3"/>
    <origin xyz="0.09 0 0.023" rpy="0 0 0"/>
  </joint>
  <link name="prop_3">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.127" length="0.01"/></geometry>
    </collision>
  </link>
  <joint name="motor_3_to_prop_3" type="continuous">
    <axis xyz="0 0 1"/>
    <parent link="motor_3"/><child link="prop_3"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="skid_left">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="7.2e-07" ixy="0" ixz="0" iyy="0.0002256933333" iyz="0" izz="0.0002256933333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.006" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="base_to_skid_left" type="fixed">
    <parent link="base_link"/><child link="skid_left"/>
    <origin xyz="0 0.1 -0.18" rpy="0 0 0"/>
  </joint>
  <link name="skid_right">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="7.2e-07" ixy="0" ixz="0" iyy="0.0002256933333" iyz="0" izz="0.0002256933333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.006" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="base_to_skid_right" type="fixed">
    <parent link="base_link"/><child link="skid_right"/>
    <origin xyz="0 -0.1 -0.18" rpy="0 0 0"/>
  </joint>
  <link name="stage_mount"/>
  <joint name="base_to_stage_mount" type="fixed">
    <parent link="base_link"/><child link="stage_mount"/>
    <origin xyz="0 0 -0.025" rpy="0 0 0"/>
  </joint>
</robot>
