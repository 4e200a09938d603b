<?xml version="1.0"?>
<!-- An example 12-joint quadruped of drake-tail's own (not a vendor model): a 13.0 kg robot of
     primitive geometry with the mass budget of a small electric quadruped. Frame: x forward,
     y left, z up, origin at the trunk's geometric centre. The trunk (7.0 kg with battery and
     electronics) has its CoM 2 cm ahead of and 1 cm above its centre and its principal axes
     pitched by 0.1 rad (the inertial origin's rpy). Each leg: hip abduction (axis x), hip pitch
     and knee (axis y; positive = leg swings forward / shank folds back with a negative knee), a
     hip motor housing (0.55 kg), a thigh (0.80 kg) and a shank with its foot (0.15 + 0.05 kg);
     every joint has a transmission with an actuator (effort limit 25 N m), joint limits, and
     the left and right legs mirror each other (the model is symmetric about its x-z plane).
     drake-tail import-robot urdf/quadruped.urdf derives the template from it; the robot file
     drake_tail/data/robots/quadruped.yaml uses it with a 0.6 kg tail mounted at the rear. -->
<robot name="example_quadruped">
  <material name="trunk_blue"><color rgba="0.2 0.35 0.7 1"/></material>
  <material name="leg_grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="foot_black"><color rgba="0.08 0.08 0.08 1"/></material>
  <link name="trunk">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0 0.1 0"/>
      <mass value="7"/>
      <inertia ixx="0.0366333" ixy="0" ixz="0" iyy="0.131833" iyz="0" izz="0.151667"/>
    </inertial>
    <visual name="trunk_box">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.46 0.22 0.12"/></geometry>
      <material name="trunk_blue"/>
    </visual>
    <collision name="trunk_box">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.46 0.22 0.12"/></geometry>
    </collision>
  </link>
  <link name="fl_hip">
    <inertial>
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000556875" ixy="0" ixz="0" iyy="0.000571771" iyz="0" izz="0.000571771"/>
    </inertial>
    <visual name="fl_hip_motor">
      <origin xyz="0 0.04 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="fl_hip_abduction" type="revolute">
    <parent link="trunk"/>
    <child link="fl_hip"/>
    <origin xyz="0.19 0.07 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="25" velocity="30"/>
  </joint>
  <link name="fl_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00304667" ixy="0" ixz="0" iyy="0.003075" iyz="0" izz="0.000241667"/>
    </inertial>
    <visual name="fl_thigh_box">
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.045 0.04 0.21"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="fl_hip_pitch" type="revolute">
    <parent link="fl_hip"/>
    <child link="fl_thigh"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="25" velocity="30"/>
  </joint>
  <link name="fl_shank">
    <inertial>
      <origin xyz="0 0 -0.1275" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00096715" ixy="0" ixz="0" iyy="0.00096715" iyz="0" izz="1.88e-05"/>
    </inertial>
    <visual name="fl_shank_rod">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="leg_grey"/>
    </visual>
    <visual name="fl_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision name="fl_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="fl_knee" type="revolute">
    <parent link="fl_thigh"/>
    <child link="fl_shank"/>
    <origin xyz="0 0 -0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="25" velocity="30"/>
  </joint>
  <link name="fr_hip">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000556875" ixy="0" ixz="0" iyy="0.000571771" iyz="0" izz="0.000571771"/>
    </inertial>
    <visual name="fr_hip_motor">
      <origin xyz="0 -0.04 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="fr_hip_abduction" type="revolute">
    <parent link="trunk"/>
    <child link="fr_hip"/>
    <origin xyz="0.19 -0.07 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="25" velocity="30"/>
  </joint>
  <link name="fr_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00304667" ixy="0" ixz="0" iyy="0.003075" iyz="0" izz="0.000241667"/>
    </inertial>
    <visual name="fr_thigh_box">
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.045 0.04 0.21"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="fr_hip_pitch" type="revolute">
    <parent link="fr_hip"/>
    <child link="fr_thigh"/>
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="25" velocity="30"/>
  </joint>
  <link name="fr_shank">
    <inertial>
      <origin xyz="0 0 -0.1275" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00096715" ixy="0" ixz="0" iyy="0.00096715" iyz="0" izz="1.88e-05"/>
    </inertial>
    <visual name="fr_shank_rod">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="leg_grey"/>
    </visual>
    <visual name="fr_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision name="fr_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="fr_knee" type="revolute">
    <parent link="fr_thigh"/>
    <child link="fr_shank"/>
    <origin xyz="0 0 -0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="25" velocity="30"/>
  </joint>
  <link name="rl_hip">
    <inertial>
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000556875" ixy="0" ixz="0" iyy="0.000571771" iyz="0" izz="0.000571771"/>
    </inertial>
    <visual name="rl_hip_motor">
      <origin xyz="0 0.04 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="rl_hip_abduction" type="revolute">
    <parent link="trunk"/>
    <child link="rl_hip"/>
    <origin xyz="-0.19 0.07 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="25" velocity="30"/>
  </joint>
  <link name="rl_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00304667" ixy="0" ixz="0" iyy="0.003075" iyz="0" izz="0.000241667"/>
    </inertial>
    <visual name="rl_thigh_box">
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.045 0.04 0.21"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="rl_hip_pitch" type="revolute">
    <parent link="rl_hip"/>
    <child link="rl_thigh"/>
    <origin xyz="0 0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="25" velocity="30"/>
  </joint>
  <link name="rl_shank">
    <inertial>
      <origin xyz="0 0 -0.1275" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00096715" ixy="0" ixz="0" iyy="0.00096715" iyz="0" izz="1.88e-05"/>
    </inertial>
    <visual name="rl_shank_rod">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="leg_grey"/>
    </visual>
    <visual name="rl_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision name="rl_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="rl_knee" type="revolute">
    <parent link="rl_thigh"/>
    <child link="rl_shank"/>
    <origin xyz="0 0 -0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="25" velocity="30"/>
  </joint>
  <link name="rr_hip">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000556875" ixy="0" ixz="0" iyy="0.000571771" iyz="0" izz="0.000571771"/>
    </inertial>
    <visual name="rr_hip_motor">
      <origin xyz="0 -0.04 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="rr_hip_abduction" type="revolute">
    <parent link="trunk"/>
    <child link="rr_hip"/>
    <origin xyz="-0.19 -0.07 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="25" velocity="30"/>
  </joint>
  <link name="rr_thigh">
    <inertial>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00304667" ixy="0" ixz="0" iyy="0.003075" iyz="0" izz="0.000241667"/>
    </inertial>
    <visual name="rr_thigh_box">
      <origin xyz="0 0 -0.105" rpy="0 0 0"/>
      <geometry><box size="0.045 0.04 0.21"/></geometry>
      <material name="leg_grey"/>
    </visual>
  </link>
  <joint name="rr_hip_pitch" type="revolute">
    <parent link="rr_hip"/>
    <child link="rr_thigh"/>
    <origin xyz="0 -0.09 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="25" velocity="30"/>
  </joint>
  <link name="rr_shank">
    <inertial>
      <origin xyz="0 0 -0.1275" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00096715" ixy="0" ixz="0" iyy="0.00096715" iyz="0" izz="1.88e-05"/>
    </inertial>
    <visual name="rr_shank_rod">
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.2"/></geometry>
      <material name="leg_grey"/>
    </visual>
    <visual name="rr_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision name="rr_foot">
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="rr_knee" type="revolute">
    <parent link="rr_thigh"/>
    <child link="rr_shank"/>
    <origin xyz="0 0 -0.21" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="0.0" effort="25" velocity="30"/>
  </joint>
  <transmission type="SimpleTransmission" name="fl_hip_abduction_transmission">
    <actuator name="fl_hip_abduction_motor"/>
    <joint name="fl_hip_abduction"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="fl_hip_pitch_transmission">
    <actuator name="fl_hip_pitch_motor"/>
    <joint name="fl_hip_pitch"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="fl_knee_transmission">
    <actuator name="fl_knee_motor"/>
    <joint name="fl_knee"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="fr_hip_abduction_transmission">
    <actuator name="fr_hip_abduction_motor"/>
    <joint name="fr_hip_abduction"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="fr_hip_pitch_transmission">
    <actuator name="fr_hip_pitch_motor"/>
    <joint name="fr_hip_pitch"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="fr_knee_transmission">
    <actuator name="fr_knee_motor"/>
    <joint name="fr_knee"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rl_hip_abduction_transmission">
    <actuator name="rl_hip_abduction_motor"/>
    <joint name="rl_hip_abduction"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rl_hip_pitch_transmission">
    <actuator name="rl_hip_pitch_motor"/>
    <joint name="rl_hip_pitch"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rl_knee_transmission">
    <actuator name="rl_knee_motor"/>
    <joint name="rl_knee"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rr_hip_abduction_transmission">
    <actuator name="rr_hip_abduction_motor"/>
    <joint name="rr_hip_abduction"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rr_hip_pitch_transmission">
    <actuator name="rr_hip_pitch_motor"/>
    <joint name="rr_hip_pitch"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="rr_knee_transmission">
    <actuator name="rr_knee_motor"/>
    <joint name="rr_knee"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
