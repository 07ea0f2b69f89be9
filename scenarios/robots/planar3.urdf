<?xml version="1.0"?>
<!--
  A 3-link planar arm in a vertical plane, for checking the URDF path against the closed-form
  planar arm (mms.Arm.planar). Made up for mms, not a real robot.

  Every joint axis is z and every link lies along its own x axis, so q_1 is link 1's angle
  from the base x axis and q_i (i > 1) is link i's angle relative to link i-1. Use it with
  gravity along -y (gravity = (0, -9.81, 0)): then base x is horizontal and the angles are
  from the horizontal, as in the closed form.

    link  length  mass  com (along the link)  inertia about the com (z)
     1    1.2 m   5 kg  0.6 m                 0.602  kg m^2
     2    0.9 m   4 kg  0.45 m                0.2716 kg m^2
     3    0.6 m   2 kg  0.3 m                 0.0608 kg m^2

  Inertias: each link is a uniform solid rod of radius r = 0.04 m, about its centre:
  I_zz = I_yy = m (L^2 / 12 + r^2 / 4), I_xx = m r^2 / 2 (only I_zz matters in the plane;
  the small radius keeps the tensor positive definite). The tool frame (fixed, massless) is
  the tip of link 3.
-->
<robot name="planar3">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415927" upper="3.1415927" effort="1000" velocity="10"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0.6 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.602" iyz="0" izz="0.602"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="1.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415927" upper="3.1415927" effort="1000" velocity="10"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.45 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0032" ixy="0" ixz="0" iyy="0.2716" iyz="0" izz="0.2716"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.9 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415927" upper="3.1415927" effort="1000" velocity="10"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.0608" iyz="0" izz="0.0608"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link_3"/>
    <child link="tool"/>
    <origin xyz="0.6 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
