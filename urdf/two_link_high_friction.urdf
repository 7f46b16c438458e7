<?xml version="1.0"?>
<!-- The paper's arm with much higher joint friction: damping 2.0 N m s/rad and dry friction 1.5 N m on both joints. -->
<robot name="two_link_high_friction">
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
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.05 0.05"/></geometry>
      <material name="link2_color"><color rgba="0.2 0.7 0.4 1"/></material>
    </visual>
  </link>
  <joint name="joint1" type="continuous">
    <origin xyz="0 0.15 2.2" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100" velocity="30"/>
    <dynamics damping="2.0" friction="1.5"/>
  </joint>
  <joint name="joint2" type="continuous">
    <origin xyz="1.0 0.06 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 -1 0"/>
    <limit effort="100" velocity="30"/>
    <dynamics damping="2.0" friction="1.5"/>
  </joint>
</robot>
