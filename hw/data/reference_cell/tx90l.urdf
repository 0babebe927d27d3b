<?xml version="1.0"?>
<!--
  Staubli TX90L, 6 axes, with a Schunk PG70 gripper and a tcp frame 0.220 m beyond the flange.
  Kinematics: ros-industrial/staubli_experimental, staubli_tx90_support/urdf/tx90l_macro.xacro
  (Apache-2.0); joint limits and maximum speeds from Staubli's TX90 instruction manual as quoted
  there. SI units: m, rad, rad/s. At all-zero joints the arm points straight up (flange at
  z = 1.628 m). Plan at a speed override (for example 30 %), never at the maximum speeds.
  Collision geometry: simple cylinders sized like the real arm (not the vendor meshes); they
  become capsules in code (hw/robot_model.h). Efforts are unknown and unused (0).
-->
<robot name="tx90l">
  <!-- Visual geometry (the collision shapes themselves), so that ROS viewers (RViz, urdf_viewer)
       show the arm and its gripper; bodyspace reads only the collision elements. -->
  <material name="staubli_yellow"><color rgba="0.96 0.75 0.05 1"/></material>
  <material name="gripper_grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <link name="base_link">
    <visual name="base">
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.25"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="base">
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.25"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <visual name="shoulder">
      <origin xyz="0 0 -0.060" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="shoulder">
      <origin xyz="0 0 -0.060" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <visual name="upper_arm">
      <origin xyz="0 0.025 0.250" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.5"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="upper_arm">
      <origin xyz="0 0.025 0.250" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <visual name="elbow">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.16"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="elbow">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.16"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <visual name="forearm">
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.3"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="forearm">
      <origin xyz="0 0 0.250" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.3"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <visual name="wrist">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <visual name="flange_disc">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="flange_disc">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.478" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -180 .. 180 deg, 400 deg/s -->
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="6.981317007977318" effort="0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.050 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -130 .. 147.5 deg, 390 deg/s -->
    <limit lower="-2.2689280275926285" upper="2.5743606466916362" velocity="6.806784082777885" effort="0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0.050 0.500" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -145 .. 145 deg, 420 deg/s -->
    <limit lower="-2.530727415391778" upper="2.530727415391778" velocity="7.3303828583761845" effort="0"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -270 .. 270 deg, 540 deg/s -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="9.42477796076938" effort="0"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.550" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -115 .. 140 deg, 475 deg/s -->
    <limit lower="-2.007128639793479" upper="2.443460952792061" velocity="8.290313946973065" effort="0"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.100" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -270 .. 270 deg, 760 deg/s -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="13.264502315156905" effort="0"/>
  </joint>
  <!-- ROS-Industrial frames (REP 199): flange has x along the tool axis, tool0 has z
       along it. Both share link_6's origin, so tool0 equals link_6 in orientation. -->
  <link name="flange"/>
  <joint name="link_6-flange" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="tool0"/>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <!-- Schunk PG70 parallel gripper: palm about 114 (jaw travel, x) x 82 (y) x 80 mm
       (approach, z); two custom fingers as thin cylinders whose rounded tips end at
       the TCP. In code every cylinder becomes a capsule around its axis and the box a
       capsule along its longest side. -->
  <link name="gripper">
    <visual name="gripper_palm">
      <origin xyz="0 0 0.040" rpy="0 0 0"/>
      <geometry><box size="0.114 0.082 0.080"/></geometry>
      <material name="gripper_grey"/>
    </visual>
    <collision name="gripper_palm">
      <origin xyz="0 0 0.040" rpy="0 0 0"/>
      <geometry><box size="0.114 0.082 0.080"/></geometry>
    </collision>
    <visual name="gripper_finger_left">
      <origin xyz="0.025 0 0.144" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.128"/></geometry>
      <material name="gripper_grey"/>
    </visual>
    <collision name="gripper_finger_left">
      <origin xyz="0.025 0 0.144" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.128"/></geometry>
    </collision>
    <visual name="gripper_finger_right">
      <origin xyz="-0.025 0 0.144" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.128"/></geometry>
      <material name="gripper_grey"/>
    </visual>
    <collision name="gripper_finger_right">
      <origin xyz="-0.025 0 0.144" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.128"/></geometry>
    </collision>
  </link>
  <joint name="tool0-gripper" type="fixed">
    <parent link="tool0"/>
    <child link="gripper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- Tool centre point of the original system's data generators: 220 mm beyond the
       flange along the approach axis, between the finger tips. -->
  <link name="tcp"/>
  <joint name="gripper-tcp" type="fixed">
    <parent link="gripper"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.220" rpy="0 0 0"/>
  </joint>
</robot>
