<?xml version="1.0"?>
<!-- A test arm with a parallel gripper: two independent joints (j1, j_left) and two mimic
     joints (j_tilt follows j1, j_right mirrors j_left), with the extras real files carry. -->
<robot name="gripper" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/><texture/></material>
  <link name="base">
    <!-- Never moves: its (non-physical) inertia cannot matter and only warns. -->
    <inertial><mass value="2"/><inertia ixx="-1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry><material name="grey"/></visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.25 0 0" rpy="0 0 0.3"/><mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.031"/></inertial>
    <visual><geometry><cylinder radius="0.02" length="0.5"/></geometry>
      <material name="red"><color rgba="1 0 0"/></material></visual>
    <collision><geometry><cylinder radius="0.02" length="0.5"/></geometry></collision>
  </link>
  <link name="wrist">
    <inertial><origin xyz="0.05 0.01 0.02"/><mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0.00001" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/></inertial>
  </link>
  <link name="palm">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>
  <link name="finger_left">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00002"/></inertial>
  </link>
  <link name="finger_right">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00002"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="40" velocity="2"/><dynamics damping="0.1" friction="0.2"/>
  </joint>
  <joint name="j_tilt" type="revolute">
    <parent link="arm"/><child link="wrist"/><origin xyz="0.5 0 0" rpy="0.2 0 0"/><axis xyz="1 0 0"/>
    <mimic joint="j1" multiplier="0.5" offset="0.1"/>
  </joint>
  <joint name="palm_mount" type="fixed">
    <parent link="wrist"/><child link="palm"/><origin xyz="0.1 0 0"/>
  </joint>
  <joint name="j_left" type="prismatic">
    <parent link="palm"/><child link="finger_left"/><origin xyz="0.04 0.02 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="j_right" type="prismatic">
    <parent link="palm"/><child link="finger_right"/><origin xyz="0.04 -0.02 0"/><axis xyz="0 1 0"/>
    <mimic joint="j_left" multiplier="-1"/>
  </joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint></transmission>
  <gazebo reference="arm"><material>Gazebo/Red</material></gazebo>
  <xacro:property name="unused" value="1"/>
</robot>
