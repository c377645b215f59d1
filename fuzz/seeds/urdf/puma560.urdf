<?xml version="1.0"?>
<!-- PUMA 560 written as URDF from the modified (Craig) DH table and the inertial parameters of
     generated/robots/puma560_plain.toml (Armstrong, Khatib & Burdick 1986): the same arm both
     ways. Joint i's origin is RotX(alpha_{i-1}) TransX(a_{i-1}) TransZ(d_i), i.e.
     xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0); its axis is z. URDF link i is
     DH frame i, so each inertial is the spec's com and tensor unchanged, except link 1: AKB give
     only Izz = 0.35 about axis 1 (and no mass), which breaks the triangle inequality; here
     ixx = iyy = 0.175 makes it a rigid body without changing the arm's dynamics (link 1 only
     turns about z). Rotor inertias have no URDF element and are left out. -->
<robot name="PUMA 560">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0.175" ixy="0" ixz="0" iyy="0.175" iyz="0" izz="0.35"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 -0.016"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 -0.070 0.014"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.0125" iyz="0" izz="0.066"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 -0.019"/>
      <mass value="0.82"/>
      <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.8e-3" iyz="0" izz="1.3e-3"/>
    </inertial>
  </link>
  <link name="link5">
    <inertial>
      <mass value="0.34"/>
      <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.3e-3" iyz="0" izz="0.4e-3"/>
    </inertial>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032"/>
      <mass value="0.09"/>
      <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/>
    </inertial>
  </link>
  <joint name="q1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7925" upper="2.7925" velocity="8.0" effort="97.6"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.2435 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9270" upper="0.7854" velocity="10.0" effort="186.4"/>
  </joint>
  <joint name="q3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 -0.0934" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7854" upper="3.9270" velocity="10.0" effort="89.4"/>
  </joint>
  <joint name="q4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="-0.0203 -0.4331 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9199" upper="2.9671" velocity="5.0" effort="24.2"/>
  </joint>
  <joint name="q5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453" upper="1.7453" velocity="5.0" effort="20.1"/>
  </joint>
  <joint name="q6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.6426" upper="4.6426" velocity="5.0" effort="21.3"/>
  </joint>
</robot>
