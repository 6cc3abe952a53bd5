<?xml version="1.0"?>
<!-- A 3-joint arm with a two-finger gripper whose second finger mimics the first. -->
<robot name="my_arm">
  <link name="world"/>
  <link name="base"><inertial><mass value="4"/><inertia ixx="0.02" iyy="0.02" izz="0.02"/></inertial></link>
  <link name="shoulder">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="upper_arm">
    <inertial><origin xyz="0.2 0 0" rpy="0 0.1 0"/><mass value="1.5"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.021"/></inertial>
    <visual><geometry><box size="0.4 0.05 0.05"/></geometry><material name="blue"><color rgba="0 0 1 1"/></material></visual>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0.15 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="hand"><inertial><origin xyz="0.03 0 0"/><mass value="0.3"/><inertia ixx="0.0002" iyy="0.0002" izz="0.0002"/></inertial></link>
  <link name="finger_a"><inertial><origin xyz="0.02 0 0"/><mass value="0.04"/><inertia ixx="0.00001" iyy="0.00001" izz="0.00001"/></inertial></link>
  <link name="finger_b"><inertial><origin xyz="0.02 0 0"/><mass value="0.04"/><inertia ixx="0.00001" iyy="0.00001" izz="0.00001"/></inertial></link>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint>
  <joint name="waist" type="revolute"><parent link="base"/><child link="shoulder"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="shoulder_pitch" type="revolute"><parent link="shoulder"/><child link="upper_arm"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/></joint>
  <joint name="wrist_mount" type="fixed"><parent link="forearm"/><child link="hand"/><origin xyz="0.3 0 0"/></joint>
  <joint name="finger_a_joint" type="prismatic"><parent link="hand"/><child link="finger_a"/><origin xyz="0.06 0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.03" effort="10" velocity="0.1"/></joint>
  <joint name="finger_b_joint" type="prismatic"><parent link="hand"/><child link="finger_b"/><origin xyz="0.06 -0.01 0"/><axis xyz="0 1 0"/>
    <mimic joint="finger_a_joint" multiplier="-1" offset="0"/></joint>
  <gazebo reference="hand"><selfCollide>false</selfCollide></gazebo>
</robot>
