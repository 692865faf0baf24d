<?xml version="1.0"?>
<!-- Template of the nominal cpgquad robot (every scale factor 1). cpgquad.urdf.write_urdf
     rewrites masses, inertias, sizes and origins from RobotSpec and a Morphology (paper eqs 1-10);
     the numbers below are only the nominal values and are never read as parameters. -->
<robot name="cpgquad">
  <material name="pla_body"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="pla_leg"><color rgba="0.90 0.55 0.15 1"/></material>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.109956"/>
      <inertia ixx="5.61234e-05" ixy="0" ixz="0" iyy="0.000122097" iyz="0" izz="0.000155771"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.07 0.035"/></geometry>
      <material name="pla_body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.11 0.07 0.035"/></geometry>
    </collision>
  </link>
  <link name="FL_leg">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.00486947"/>
      <inertia ixx="1.04491e-06" ixy="0" ixz="0" iyy="1.04491e-06" iyz="0" izz="6.08684e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
      <material name="pla_leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
    </collision>
  </link>
  <joint name="FL_joint" type="revolute">
    <parent link="body"/>
    <child link="FL_leg"/>
    <origin xyz="0.045 0.025 -0.0175" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.2" velocity="10.47"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FR_leg">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.00486947"/>
      <inertia ixx="1.04491e-06" ixy="0" ixz="0" iyy="1.04491e-06" iyz="0" izz="6.08684e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
      <material name="pla_leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
    </collision>
  </link>
  <joint name="FR_joint" type="revolute">
    <parent link="body"/>
    <child link="FR_leg"/>
    <origin xyz="0.045 -0.025 -0.0175" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.2" velocity="10.47"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="HL_leg">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.00486947"/>
      <inertia ixx="1.04491e-06" ixy="0" ixz="0" iyy="1.04491e-06" iyz="0" izz="6.08684e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
      <material name="pla_leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
    </collision>
  </link>
  <joint name="HL_joint" type="revolute">
    <parent link="body"/>
    <child link="HL_leg"/>
    <origin xyz="-0.045 0.025 -0.0175" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.2" velocity="10.47"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="HR_leg">
    <inertial>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <mass value="0.00486947"/>
      <inertia ixx="1.04491e-06" ixy="0" ixz="0" iyy="1.04491e-06" iyz="0" izz="6.08684e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
      <material name="pla_leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><cylinder length="0.05" radius="0.005"/></geometry>
    </collision>
  </link>
  <joint name="HR_joint" type="revolute">
    <parent link="body"/>
    <child link="HR_leg"/>
    <origin xyz="-0.045 -0.025 -0.0175" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.2" velocity="10.47"/>
    <dynamics damping="0" friction="0"/>
  </joint>
</robot>
