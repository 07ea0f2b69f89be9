<?xml version="1.0"?>
<!--
  UR5 (CB-series), 6 revolute joints, fixed base. Written for mms from published numbers;
  no meshes, no xacro.

  Source of the numbers: the published UR5 parameters of Universal Robots ("DH parameters for
  calculations of kinematics and dynamics"), as carried in the ros-industrial/universal_robot
  repository: ur_description/config/ur5/physical_parameters.yaml (DH d1, a2, a3, d4, d5, d6,
  link masses, the measured link radii and lengths) and the UR5 DH / mass / centre-of-mass
  table quoted from urcontrol.conf in ur_description/urdf/ur5.urdf.xacro:
    standard DH  a     = (0, -0.425, -0.39225, 0, 0, 0) m
                 d     = (0.089159, 0, 0, 0.10915, 0.09465, 0.0823) m
                 alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)
    mass  = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879) kg
    centre of mass of link i in DH frame i = (0, -0.02561, 0.00193), (0.2125, 0, 0.11336),
      (0.11993, 0, 0.0265), (0, -0.0018, 0.01634), (0, 0.0018, 0.01634), (0, 0, -0.001159) m
  The base link is fixed to the world and carries no inertial (its mass never enters the
  dynamics). Limits: +-2 pi, effort 150/150/150/28/28/28 N m, velocity 3.15/3.2 rad/s.

  Derived here:
  - Frames. URDF link i is DH frame i-1 turned by q_i about its z axis, so every joint axis is
    z, joint 1 sits at the base origin, and joint i+1 has origin xyz = (a_i, 0, d_i),
    rpy = (alpha_i, 0, 0) (that is Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)). The tool0 frame
    (fixed) is DH frame 6, the flange. q = 0 is the DH zero (arm stretched along -x).
  - Centres of mass: the published DH-frame values mapped into the URDF link frames,
    c_urdf = (a_i, 0, d_i) + Rot_x(alpha_i) c_dh.
  - Inertias: UR publishes no inertia tensors for the UR5, so each link is a solid cylinder
    about its centre of mass, as the ROS description approximates them, with the radius and
    length the ROS package measured (physical_parameters.yaml: shoulder 0.075 x 0.178, upper
    arm 0.06 x 0.425, forearm 0.06 x 0.39225, wrist 1 0.06 x 0.095, wrist 2 0.06 x 0.085,
    wrist 3 0.0375 x 0.0305 m): I_axis = m r^2 / 2, I_perp = m (3 r^2 + L^2) / 12. The
    cylinder axis is the DH x axis (along the link) for the upper arm and forearm, and the DH z
    axis (the axis of the next joint, which the link houses) for the shoulder and wrist links;
    the tensor is then rotated by Rot_x(alpha_i) into the URDF frame. Cylinder inertias are
    positive definite and satisfy the triangle inequality by construction. Values rounded to
    12 decimals.
-->
<robot name="ur5">
  <link name="base_link"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.063549" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.014972358333" ixy="0" ixz="0" iyy="0.01040625" iyz="0" izz="0.014972358333"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.133885835417" iyz="0" izz="0.133885835417"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.27232 0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.031216803516" iyz="0" izz="0.031216803516"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.002013889583" ixy="0" ixz="0" iyy="0.0021942" iyz="0" izz="0.002013889583"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.001831039583" ixy="0" ixz="0" iyy="0.0021942" iyz="0" izz="0.001831039583"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2831853" upper="6.2831853" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.0624758e-05" ixy="0" ixz="0" iyy="8.0624758e-05" iyz="0" izz="0.000132117187"/>
    </inertial>
  </link>
  <joint name="flange_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
