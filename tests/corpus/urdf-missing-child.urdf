<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <link name="a">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.08" izz="0.085"/></inertial>
  </link>
  <link name="b">
    <inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.08" izz="0.085"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  </joint>
</robot>
