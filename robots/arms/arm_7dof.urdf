<?xml version="1.0"?>
<!-- A 7-DoF arm in the spirit of the Barrett WAM: shoulder yaw/pitch/roll, elbow, wrist yaw/pitch/roll.
     Written by the wbc project. -->
<robot name="arm_7dof">
  <link name="base"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="5.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial><visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.2"/></geometry></visual></link>
  <joint name="j1_shoulder_yaw" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.35" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.6" upper="2.6" effort="60" velocity="2"/></joint>
  <link name="l1"><inertial><origin xyz="0 0 -0.05" rpy="0 0 0"/><mass value="8.0"/><inertia ixx="0.13" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.11"/></inertial><visual><origin xyz="0 0 -0.05" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j2_shoulder_pitch" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="60" velocity="2"/></joint>
  <link name="l2"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="4.0"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial><visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j3_shoulder_roll" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.8" upper="2.8" effort="45" velocity="2"/></joint>
  <link name="l3"><inertial><origin xyz="0 0 0.3" rpy="0 0 0"/><mass value="3.5"/><inertia ixx="0.06" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.005"/></inertial><visual><origin xyz="0 0 0.3" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j4_elbow" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.045 0 0.55" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.9" upper="3.1" effort="30" velocity="2"/></joint>
  <link name="l4"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial><visual><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j5_wrist_yaw" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="-0.045 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-4.8" upper="1.3" effort="10" velocity="3"/></joint>
  <link name="l5"><inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial><visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j6_wrist_pitch" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="10" velocity="3"/></joint>
  <link name="l6"><inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0005"/></inertial><visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="j7_wrist_roll" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" effort="5" velocity="3"/></joint>
  <link name="l7"><inertial><origin xyz="0 0 0.01" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial><visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></visual></link>
  <joint name="tool_joint" type="fixed"><parent link="l7"/><child link="tool"/><origin xyz="0 0 0.06" rpy="0 0 0"/></joint>
  <link name="tool"></link>
</robot>
