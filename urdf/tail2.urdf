<?xml version="1.0"?>
<!-- Spatial body + 2-DOF tail template (drake-tail, docs/spatial.md), paper defaults.
     Body frame: x forward, y left, z up, origin at the body CoM; the body floats freely
     (no joint to the world: Drake adds a
     quaternion floating joint named 'body'). The tail is hinged r = 0.4 m behind the body
     CoM through two revolute joints in series: first tail_pitch (q) about the body's -y axis
     (as the planar hinge), then tail_yaw (psi) about the pitch link's z axis (a lateral swing).
     The tail CoM is l = 0.5 m beyond the hinge along the tail's -x axis, so its direction in
     the body frame is u = Ry(-q) Rz(psi) (-1, 0, 0) = (-cos psi cos q, -sin psi, -cos psi sin q):
     with psi = 0, q = 0 points straight back and q = +90 deg straight down, as in the planar
     tail.urdf. The gimbal is singular only with the tail pointing straight sideways
     (psi = +-90 deg). The pitch link between the two joints is massless (Drake accepts it since
     the tail beyond it has mass). drake_tail.drake.spatial_plant rewrites masses, inertias and lengths on load. -->
<robot name="tail2_template">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.2"/>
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
  <link name="tail_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual name="tail_hinge">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="hinge_black"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
  </link>
  <joint name="tail_pitch" type="continuous">
    <parent link="body"/>
    <child link="tail_pitch_link"/>
    <origin xyz="-0.4 0 0" rpy="0 0 0"/>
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
  <joint name="tail_yaw" type="continuous">
    <parent link="tail_pitch_link"/>
    <child link="tail"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <transmission type="SimpleTransmission" name="tail_yaw_transmission">
    <actuator name="tail_yaw_motor"/>
    <joint name="tail_yaw"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="tail_pitch_transmission">
    <actuator name="tail_pitch_motor"/>
    <joint name="tail_pitch"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
