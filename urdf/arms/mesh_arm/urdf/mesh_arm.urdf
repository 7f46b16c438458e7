<?xml version="1.0"?>
<!-- armlab's three_link arm drawn with meshes, as real descriptions are: package:// URIs to OBJ, binary STL and COLLADA files
     of this package (armlab_mesh_arm), with a scale on one of them. The dynamics are three_link's. -->
<!-- A 3-DoF planar arm in the paper's conventions (z up, links along +x, axes 0 -1 0 so that positive q lifts): uniform rods
     l = 0.5, 0.4, 0.3 m, m = 2.0, 1.5, 1.0 kg (I = m l^2/12 about the COM), damping 0.2 N m s/rad, dry friction 0.1 N m.
     Made here for armlab; not a commercial robot. -->
<robot name="mesh_arm">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.6" rpy="0 0 0"/>
      <geometry><mesh filename="package://armlab_mesh_arm/meshes/base.obj"/></geometry>
      <material name="base"><color rgba="0.4 0.4 0.45 1"/></material>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.041666666666666664"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://armlab_mesh_arm/meshes/link1.stl"/></geometry>
      <material name="link1"><color rgba="0.2 0.45 0.8 1"/></material>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0.12 1.2" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="60" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.020000000000000004" iyz="0" izz="0.020000000000000004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://armlab_mesh_arm/meshes/link2.dae"/></geometry>
      <material name="link2"><color rgba="0.2 0.7 0.4 1"/></material>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.5 0.05 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="40" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://armlab_mesh_arm/meshes/link3.stl" scale="1 1.5 1.5"/></geometry>
      <material name="link3"><color rgba="0.85 0.5 0.2 1"/></material>
    </visual>
  </link>
  <joint name="joint3" type="revolute">
    <origin xyz="0.4 0.05 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="20" velocity="10"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
</robot>
