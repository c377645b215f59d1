<?xml version="1.0"?>
<!-- A six-joint arm with general placements, written for these tests (made-up numbers): joint
     origins with roll, pitch and yaw that are not multiples of pi/2, axes off the frame axes (and
     one not of unit length), a prismatic joint, full inertia tensors with products of inertia
     and rotated inertial frames, two fixed joints in a row inside the chain (a yaw, then a pitch
     of pi/2: the folded origin of a3 sits at gimbal lock), and a tilted tool frame. -->
<robot name="skew6">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.02 0.08" rpy="0.1 0.2 0.3"/>
      <mass value="3.1"/>
      <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 -0.01 0.02" rpy="-0.4 0.25 1.0"/>
      <mass value="2.4"/>
      <inertia ixx="0.006" ixy="-0.0005" ixz="0.0004" iyy="0.031" iyz="0.0003" izz="0.03"/>
    </inertial>
  </link>
  <link name="l2_plate">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0.7 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="l2_bracket">
    <inertial>
      <origin xyz="0 0.01 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0.00001" ixz="0" iyy="0.0001" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.0 0.1 0.0" rpy="0 0 0.5"/>
      <mass value="1.6"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0.0" iyy="0.003" iyz="-0.0004" izz="0.011"/>
    </inertial>
  </link>
  <link name="l4">
    <inertial>
      <origin xyz="0.0 0.0 0.05"/>
      <mass value="0.9"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0002" iyy="0.0022" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <link name="l5">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="1.2 -0.3 0.4"/>
      <mass value="0.5"/>
      <inertia ixx="0.0007" ixy="0.00005" ixz="0" iyy="0.0006" iyz="0.00003" izz="0.0005"/>
    </inertial>
  </link>
  <link name="l6">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00012"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="a1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0.02 -0.01 0.3" rpy="0.05 -0.03 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="100"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.05 0.0 0.12" rpy="0.3 -0.7 1.1"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2" upper="2" velocity="2" effort="100"/>
  </joint>
  <joint name="plate_joint" type="fixed">
    <parent link="l2"/>
    <child link="l2_plate"/>
    <origin xyz="0.3 0.01 -0.02" rpy="0 0 -0.6"/>
  </joint>
  <joint name="bracket_joint" type="fixed">
    <parent link="l2_plate"/>
    <child link="l2_bracket"/>
    <origin xyz="0.0 0.02 0.03" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="a3" type="prismatic">
    <parent link="l2_bracket"/>
    <child link="l3"/>
    <origin xyz="0.01 0.0 0.04"/>
    <axis xyz="0.36 0.48 0.8"/>
    <limit lower="-0.1" upper="0.25" velocity="0.5" effort="300"/>
  </joint>
  <joint name="a4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.0 0.22 0.01" rpy="1.0 0.5 -0.25"/>
    <axis xyz="1 1 1"/>
    <limit lower="-3" upper="3" velocity="3" effort="30"/>
  </joint>
  <joint name="a5" type="continuous">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0.0 0.0 0.11" rpy="-0.8 0.1 2.6"/>
    <axis xyz="-1 0 0"/>
    <limit velocity="4" effort="10"/>
  </joint>
  <joint name="a6" type="revolute">
    <parent link="l5"/>
    <child link="l6"/>
    <origin xyz="0.03 0.0 0.05" rpy="0.0 -1.2 0.0"/>
    <axis xyz="0.0 -0.28 0.96"/>
    <limit lower="-6" upper="6" velocity="5" effort="8"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l6"/>
    <child link="tool"/>
    <origin xyz="0.0 0.01 0.09" rpy="0.3 0.2 0.1"/>
  </joint>
</robot>
