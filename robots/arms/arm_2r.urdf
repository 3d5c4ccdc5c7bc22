<?xml version="1.0"?>
<!-- Planar 2R arm with unit links (course notes, Example 1). Written by the wbc project. -->
<robot name="arm_2r">
  <link name="base"></link>
  <joint name="joint1" type="continuous"><parent link="base"/><child link="link1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="link1"><inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/></inertial><visual><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><box size="1 0.04 0.04"/></geometry></visual></link>
  <joint name="joint2" type="continuous"><parent link="link1"/><child link="link2"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="link2"><inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/></inertial><visual><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><box size="1 0.04 0.04"/></geometry></visual></link>
  <joint name="ee_joint" type="fixed"><parent link="link2"/><child link="ee"/><origin xyz="1 0 0" rpy="0 0 0"/></joint>
  <link name="ee"></link>
</robot>
