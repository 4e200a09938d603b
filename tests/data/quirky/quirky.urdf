<?xml version="1.0"?>
<!-- A deliberately quirky model, as vendor files come: a material used but never defined
     (line of the trunk's visual), a link whose inertia fails Drake's physical-validity test
     (rear_leg: izz > ixx + iyy), a link without <inertial> (sensor_mount), a package:// mesh
     (the trunk shell, resolved from package.xml beside this file) and a COLLADA collision mesh
     Drake cannot use for collision (front_leg). The base link is behind a massless dummy root
     joined by a fixed joint (base_footprint), as ROS models often have. -->
<robot name="quirky_bot">
  <link name="base_footprint"/>
  <joint name="footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="trunk"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
  </joint>
  <link name="trunk">
    <inertial>
      <origin xyz="0.01 0 0.005" rpy="0 0.05 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.04" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://quirky_bot/meshes/shell.obj"/></geometry>
      <material name="vendor_orange"/>
    </visual>
    <collision>
      <geometry><box size="0.3 0.2 0.1"/></geometry>
    </collision>
  </link>
  <link name="front_leg">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.2"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="package://quirky_bot/meshes/leg.dae"/></geometry>
    </collision>
  </link>
  <joint name="front_hip" type="revolute">
    <parent link="trunk"/>
    <child link="front_leg"/>
    <origin xyz="0.12 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="10" velocity="20"/>
  </joint>
  <link name="rear_leg">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.2 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.2"/></geometry>
      <material name="vendor_orange"/>
    </visual>
  </link>
  <joint name="rear_hip" type="continuous">
    <parent link="trunk"/>
    <child link="rear_leg"/>
    <origin xyz="-0.12 0 -0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="sensor_mount">
    <visual>
      <geometry><sphere radius="0.02"/></geometry>
    </visual>
  </link>
  <joint name="sensor_joint" type="fixed">
    <parent link="trunk"/>
    <child link="sensor_mount"/>
    <origin xyz="0.15 0 0.06" rpy="0 0 0"/>
  </joint>
</robot>
