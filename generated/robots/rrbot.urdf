<?xml version="1.0"?>
<!-- A bare URDF in generated/robots/ becomes a robot named after the file (rrbot), with gravity
     (0, 0, -9.81) and a frame per leaf link. Modelled after the two-link "RRBot" of the
     ROS/Gazebo tutorials: a 2 m column fixed to the world, two 1 m links turning about y, and a
     sensor fixed at the tip (merged into link 2). The inertial frames of the links are rotated,
     to exercise the conversion of URDF inertia to body-frame-origin parameters. -->
<robot name="rrbot">
  <link name="world"/>
  <link name="column">
    <inertial>
      <origin xyz="0 0 1" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.34" ixy="0" ixz="0" iyy="0.34" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="fixed" type="fixed">
    <parent link="world"/>
    <child link="column"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.45" rpy="0.1 0 0.3"/>
      <mass value="1"/>
      <inertia ixx="0.084" ixy="0.001" ixz="0" iyy="0.084" iyz="0.0005" izz="0.005"/>
    </inertial>
  </link>
  <joint name="joint1" type="continuous">
    <parent link="column"/>
    <child link="link1"/>
    <origin xyz="0 0.1 1.95" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.01 0 0.45" rpy="0 0.2 0"/>
      <mass value="1"/>
      <inertia ixx="0.084" ixy="0" ixz="0.002" iyy="0.084" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.1 0.9" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="10"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.1"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="link2"/>
    <child link="sensor"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
  </joint>
</robot>
