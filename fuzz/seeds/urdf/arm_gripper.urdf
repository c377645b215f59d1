<?xml version="1.0"?>
<!-- A four-joint arm on a pedestal with a parallel gripper and a camera, written for these tests
     (representative numbers, not a product): fixed joints before the first movable joint
     (world -> pedestal), inside the chain (upper_arm -> upper_arm_ext, wrist -> ft_sensor ->
     gripper_base) and after the last one (gripper_base -> tcp); an off-path subtree with two
     prismatic fingers (the right one a mimic of the left), and a camera on a fixed joint hung on
     the forearm. The tree branches, so the tip is named: tcp. -->
<robot name="arm_gripper">
  <link name="world"/>
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.25"/>
      <mass value="20"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0.3"/>
      <mass value="3.0"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.010" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.035" iyz="0" izz="0.035"/>
    </inertial>
  </link>
  <link name="upper_arm_ext">
    <inertial>
      <origin xyz="0.05 0.01 0" rpy="0.2 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0011"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.12 0 0.01"/>
      <mass value="2.2"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.012" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <link name="camera_link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.15"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.7"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="ft_sensor">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.9"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0011"/>
    </inertial>
  </link>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0.005 0.03"/>
      <mass value="0.1"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 -0.005 0.03"/>
      <mass value="0.1"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <link name="tcp"/>
  <joint name="pedestal_joint" type="fixed">
    <parent link="world"/>
    <child link="pedestal"/>
    <origin xyz="0.5 -0.2 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="turret_joint" type="revolute">
    <parent link="pedestal"/>
    <child link="turret"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" velocity="2.5" effort="120"/>
  </joint>
  <joint name="shoulder_joint" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" velocity="2.5" effort="120"/>
  </joint>
  <joint name="upper_arm_ext_joint" type="fixed">
    <parent link="upper_arm"/>
    <child link="upper_arm_ext"/>
    <origin xyz="0.3 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_ext"/>
    <child link="forearm"/>
    <origin xyz="0 0.1 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="3.0" effort="60"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="forearm"/>
    <child link="camera_link"/>
    <origin xyz="0.1 0 0.05" rpy="0 -0.5 0"/>
  </joint>
  <joint name="wrist_joint" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" velocity="4.0" effort="20"/>
  </joint>
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="wrist"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0.06"/>
  </joint>
  <joint name="gripper_mount" type="fixed">
    <parent link="ft_sensor"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0.03" rpy="0 0 0.7853981633974483"/>
  </joint>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_left"/>
    <origin xyz="0 0.01 0.06"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.1" effort="40"/>
  </joint>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.01 0.06"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.1" effort="40"/>
    <mimic joint="finger_left_joint"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.12"/>
  </joint>
</robot>
