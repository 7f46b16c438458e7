<?xml version="1.0"?>
<package format="3">
  <name>armlab_mesh_arm</name>
  <version>0.1.0</version>
  <description>A 3-DoF arm drawn with mesh files (OBJ, binary STL, COLLADA), made for armlab to test package:// resolution and meshes in the log.</description>
  <maintainer email="armlab@localhost">armlab</maintainer>
  <license>MIT</license>
</package>
