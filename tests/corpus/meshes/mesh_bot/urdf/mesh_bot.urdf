<?xml version="1.0"?>
<!-- Test fixture: two cubes (0.2 m) as meshes, 1 m apart along x at q = 0 (prismatic
     joint j1 moves the second one along x). -->
<robot name="mesh_bot">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><mesh filename="package://mesh_bot/meshes/cube.stl"/></geometry></collision></link>
  <link name="mid"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tip"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><mesh filename="../meshes/cube.obj" scale="1 1 1"/></geometry></collision></link>
  <joint name="j1" type="prismatic"><origin xyz="1 0 0"/><parent link="base"/><child link="mid"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="mid"/><child link="tip"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
