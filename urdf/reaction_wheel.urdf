<?xml version="1.0"?>
<!-- Planar body + reaction-wheel template (paper Fig. 2 with l = 0), paper defaults (VI.A).
     Plane: x forward, z up; the planar floating base moves in x-z (axis 0 -1 0). The wheel
     (rho = 0.25 m, m1 = 2 kg, I1 = m1 rho^2 = 0.125 kg m^2) spins about its CoM on a hinge
     r = 0.4 m behind the body CoM. The spoke marks q = 0 (straight back along -x).
     drake_tail.drake.plant rewrites masses, inertias and the hinge origin before parsing, and
     adds the motor (drake:gear_ratio, drake:rotor_inertia in the transmission actuator) when
     asked. -->
<robot name="reaction_wheel_template">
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
  <link name="wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0625" ixy="0" ixz="0" iyy="0.125" iyz="0" izz="0.0625"/>
    </inertial>
    <visual name="wheel_disc">
      <origin xyz="0 -0.17 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.25" length="0.03"/></geometry>
      <material name="wheel_red"><color rgba="0.8 0.1 0.1 1"/></material>
    </visual>
    <visual name="wheel_spoke">
      <origin xyz="-0.125 -0.19 0" rpy="0 0 0"/>
      <geometry><box size="0.25 0.012 0.03"/></geometry>
      <material name="spoke_white"><color rgba="1 1 1 1"/></material>
    </visual>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="body"/>
    <child link="wheel"/>
    <origin xyz="-0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <transmission type="SimpleTransmission" name="hinge_transmission">
    <actuator name="hinge_motor"/>
    <joint name="hinge"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
