<?xml version="1.0"?>
<!-- Spatial body + three reaction wheels (drake-tail, docs/spatial.md), defaults.
     Body frame: x forward, y left, z up, origin at the body CoM; no joint to the world, so Drake
     gives the body a quaternion floating joint (named 'body'). Three thin discs spin about the
     body's x, y and z axes (joints wheel_x, wheel_y, wheel_z), their centres at the body CoM by
     default: spin inertia Iw = 0.01 kg m^2, transverse Iw / 2, mass mw = 1 kg (a uniform disc of
     radius 0.141 m). drake_tail.drake.spatial_plant rewrites masses, inertias and the mounting
     point on load. The drawn discs are offset from the joint so that they do not overlap. -->
<robot name="wheels3_template">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.2"/>
    </inertial>
    <visual name="body_box">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.3 0.2"/></geometry>
      <material name="body_grey"><color rgba="0.6 0.6 0.65 0.5"/></material>
    </visual>
    <visual name="body_nose">
      <origin xyz="0.42 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="nose_orange"><color rgba="1.0 0.5 0.1 1"/></material>
    </visual>
    <visual name="body_left_marker">
      <origin xyz="0.2 0.16 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.02 0.1"/></geometry>
      <material name="left_green"><color rgba="0.1 0.7 0.2 1"/></material>
    </visual>
    <visual name="body_top_marker">
      <origin xyz="0.2 0 0.11" rpy="0 0 0"/>
      <geometry><box size="0.3 0.1 0.02"/></geometry>
      <material name="top_blue"><color rgba="0.1 0.3 0.9 1"/></material>
    </visual>
  </link>
  <link name="wheel_x">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual name="wheel_x_disc">
      <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.09" length="0.02"/></geometry>
      <material name="wheel_red"><color rgba="0.8 0.1 0.1 1"/></material>
    </visual>
    <visual name="wheel_x_spoke">
      <origin xyz="0.315 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.012 0.012 0.09"/></geometry>
      <material name="spoke_white"><color rgba="1 1 1 1"/></material>
    </visual>
  </link>
  <link name="wheel_y">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/>
    </inertial>
    <visual name="wheel_y_disc">
      <origin xyz="0 -0.17 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.02"/></geometry>
      <material name="wheel_green"><color rgba="0.1 0.6 0.1 1"/></material>
    </visual>
    <visual name="wheel_y_spoke">
      <origin xyz="-0.045 -0.185 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.012 0.012"/></geometry>
      <material name="spoke_white"><color rgba="1 1 1 1"/></material>
    </visual>
  </link>
  <link name="wheel_z">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.01"/>
    </inertial>
    <visual name="wheel_z_disc">
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.02"/></geometry>
      <material name="wheel_blue"><color rgba="0.1 0.2 0.8 1"/></material>
    </visual>
    <visual name="wheel_z_spoke">
      <origin xyz="-0.045 0 0.135" rpy="0 0 0"/>
      <geometry><box size="0.09 0.012 0.012"/></geometry>
      <material name="spoke_white"><color rgba="1 1 1 1"/></material>
    </visual>
  </link>
  <joint name="wheel_x" type="continuous">
    <parent link="body"/>
    <child link="wheel_x"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="wheel_y" type="continuous">
    <parent link="body"/>
    <child link="wheel_y"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="wheel_z" type="continuous">
    <parent link="body"/>
    <child link="wheel_z"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <transmission type="SimpleTransmission" name="wheel_x_transmission">
    <actuator name="wheel_x_motor"/>
    <joint name="wheel_x"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="wheel_y_transmission">
    <actuator name="wheel_y_motor"/>
    <joint name="wheel_y"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="wheel_z_transmission">
    <actuator name="wheel_z_motor"/>
    <joint name="wheel_z"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
