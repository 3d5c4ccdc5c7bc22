<?xml version="1.0"?>
<!-- Revolute + prismatic arm (course notes, after Khatib CS223A): joint 1 about z, joint 2 slides along
     link 1 (d2 = distance of link 2's centre of mass from the axis); m1 = 2, l1 = 0.5, Izz1 = 0.1, m2 = 1.5,
     Izz2 = 0.05. Use with gravity [0, -9.81, 0]. Written by the wbc project. -->
<robot name="rp_arm">
  <link name="base"></link>
  <joint name="theta1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="50" velocity="3"/></joint>
  <link name="link1"><inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial><visual><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><box size="1.0 0.05 0.05"/></geometry></visual></link>
  <joint name="d2" type="prismatic"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="0.1" upper="1.5" effort="50" velocity="1"/></joint>
  <link name="link2"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial><visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.08 0.08"/></geometry></visual></link>
</robot>
