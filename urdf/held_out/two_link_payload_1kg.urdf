<?xml version="1.0"?>
<!-- Held out (used to tune nothing): the paper's arm carrying a 1 kg point payload at the tip of link 2 (link 2 inertial combined: 2 kg, COM 0.75 m, I about the COM = 1/12 + 1 x 0.25^2 + 1 x 0.25^2 = 5/24 kg m^2), effort limit 150 N m on both joints. -->
<robot name="two_link_payload_1kg">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 1.1" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 2.2"/></geometry>
      <material name="base_color"><color rgba="0.4 0.4 0.45 1"/></material>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="link1_color"><color rgba="0.2 0.45 0.8 1"/></material>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.75 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.20833333333333334" iyz="0" izz="0.20833333333333334"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="link2_color"><color rgba="0.2 0.7 0.4 1"/></material>
    </visual>
    <visual>
      <origin xyz="1.0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.08"/></geometry>
      <material name="payload_color"><color rgba="0.9 0.3 0.1 1"/></material>
    </visual>
  </link>
  <joint name="joint1" type="continuous">
    <origin xyz="0 0.15 2.2" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 -1 0"/>
    <limit effort="150" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
  <joint name="joint2" type="continuous">
    <origin xyz="1.0 0.06 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 -1 0"/>
    <limit effort="150" velocity="30"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
</robot>
