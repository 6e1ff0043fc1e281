<?xml version="1.0"?>
<!-- Seed 001: Richardson et al., "Impedance control for a pneumatic robot-based around
     pole-placement joint space controllers", Control Engineering Practice 2005: joints 2 and 3
     of the physiotherapy robot in a vertical plane, as the kernel's preset builds them
     (crates/pam-core/src/presets/seed001.rs, docs/arm.md section 8; the paper gives no
     dimensions). z up; the links lie along x at q = 0 and both axes are -y, so a positive angle
     raises the link. Each link is a uniform rod plus a counter-mass behind its joint (a fixed
     child, merged into the link by the parallel-axis theorem when read), so the chain's own
     gravity is the residual the counterbalance leaves. The hand (force sensor) ends link 3. -->
<robot name="seed001_robot">
  <link name="base_link"/>
  <joint name="joint2" type="revolute">
    <parent link="base_link"/><child link="link2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.2" effort="50" velocity="2.0"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.225 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.03375" iyz="0" izz="0.03375"/></inertial>
  </link>
  <joint name="counter2_joint" type="fixed"><parent link="link2"/><child link="counter2"/><origin xyz="-0.33 0 0" rpy="0 0 0"/></joint>
  <link name="counter2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="5.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.45 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.75" upper="0.6" effort="50" velocity="2.0"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0.20 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="counter3_joint" type="fixed"><parent link="link3"/><child link="counter3"/><origin xyz="-0.165 0 0" rpy="0 0 0"/></joint>
  <link name="counter3">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="hand_joint" type="fixed"><parent link="link3"/><child link="hand"/><origin xyz="0.40 0 0" rpy="0 0 0"/></joint>
  <link name="hand"/>
</robot>
