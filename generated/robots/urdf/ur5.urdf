<?xml version="1.0"?>
<!-- Universal Robots UR5, written for symdyn from Universal Robots' published standard DH
     parameters and link masses and centres of mass ("Parameters for calculations of kinematics
     and dynamics", Universal Robots support article). UR publishes no inertia tensors: each link
     here is a uniform cylinder (axis, radius, length chosen from the link geometry) about its
     published centre of mass. Link frames: the frame of link i is DH frame i-1 turned by q_i, so
     each joint turns about its own z axis; the inertial origin places the DH-frame data. -->
<robot name="ur5">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 -0.00193 0.063549" rpy="1.570796326795 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.2125 0.0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.133885835417" iyz="0" izz="0.133885835417"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.089159" rpy="1.570796326795 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="-0.24225 0.0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.00284375" ixy="0" ixz="0" iyy="0.030591178516" iyz="0" izz="0.030591178516"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="1.570796326795 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="-1.570796326795 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207991875" ixy="0" ixz="0" iyy="0.00207991875" iyz="0" izz="0.0012342375"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.10915" rpy="1.570796326795 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0.0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="8.4695925e-05" iyz="0" izz="0.000132117187"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.09465" rpy="-1.570796326795 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <link name="tool0"/>
  <joint name="flange" type="fixed">
    <parent link="link6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
</robot>
