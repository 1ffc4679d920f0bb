<?xml version="1.0"?>
<robot name="broken">
<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<link name="b">
  <collision>
    <geometry><sphere radius="0.1"/></geometry>
    <geometry><sphere radius="0.2"/></geometry>
  </collision>
</link>
<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>
