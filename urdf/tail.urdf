<?xml version="1.0"?>
<!-- Planar body + tail template (paper Fig. 2), paper defaults (VI.A).
     Plane: x forward, z up. The planar floating base moves in x-z (axis 0 -1 0), so a positive
     pitch is nose-up. The hinge is r = 0.4 m behind the body CoM; the tail CoM is l = 0.5 m beyond
     the hinge along the tail's -x axis, so q = 0 points straight back and q = +90 deg straight down.
     drake_tail.drake.plant rewrites masses, inertias, hinge origin and tail CoM before parsing,
     and adds the motor (drake:gear_ratio, drake:rotor_inertia in the transmission actuator) and
     enforced hinge stops (a revolute joint with limits) when asked. -->
<robot name="tail_template">
  <link name="world"/>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="2" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/>
    </inertial>
    <visual name="body_box">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.8 0.3 0.2"/></geometry>
      <material name="body_grey"><color rgba="0.6 0.6 0.65 1"/></material>
    </visual>
    <visual name="body_nose">
      <origin xyz="0.42 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="nose_orange"><color rgba="1.0 0.5 0.1 1"/></material>
    </visual>
  </link>
  <joint name="planar_base" type="planar">
    <parent link="world"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <link name="tail">
    <inertial>
      <origin xyz="-0.5 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual name="tail_rod">
      <origin xyz="-0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.012" length="0.5"/></geometry>
      <material name="tail_black"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <visual name="tail_ball">
      <origin xyz="-0.5 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="tail_ball_black"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="body"/>
    <child link="tail"/>
    <origin xyz="-0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="hinge_transmission">
    <actuator name="hinge_motor"/>
    <joint name="hinge"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
