<?xml version="1.0"?>
<!-- A four-axis SCARA with continuous joints: two continuous arm joints about z (0.325 m and
     0.275 m links), a prismatic quill moving down (axis -z) and a continuous tool roll.
     Lengths, masses and inertias are representative of a 0.6 m-reach SCARA, written for these
     tests (not a vendor's datasheet); each link's inertia is that of a uniform box or
     cylinder of its mass. -->
<robot name="scara-600">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="12.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="arm1">
    <inertial>
      <origin xyz="0.1625 0 0.02"/>
      <mass value="5.5"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.052" iyz="0" izz="0.054"/>
    </inertial>
  </link>
  <link name="arm2">
    <inertial>
      <origin xyz="0.12 0 -0.03"/>
      <mass value="3.2"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0005" iyy="0.022" iyz="0" izz="0.023"/>
    </inertial>
  </link>
  <link name="quill">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.6"/>
      <inertia ixx="0.0021" ixy="0" ixz="0" iyy="0.0021" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 -0.01"/>
      <mass value="0.25"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base_link"/>
    <child link="arm1"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit velocity="6.5" effort="60"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="arm1"/>
    <child link="arm2"/>
    <origin xyz="0.325 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="7.0" effort="30"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="arm2"/>
    <child link="quill"/>
    <origin xyz="0.275 0 -0.05"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.2" velocity="1.1" effort="150"/>
  </joint>
  <joint name="j4" type="continuous">
    <parent link="quill"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.05" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
