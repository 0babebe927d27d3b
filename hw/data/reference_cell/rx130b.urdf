<?xml version="1.0"?>
<!--
  Staubli RX130B, 6 axes, with a Schunk PG70 gripper and a tcp frame 0.220 m beyond the flange.
  No public URDF exists: geometry from two independent modified-DH tables (a lab model of a real
  RX130 and a kinematics catalogue checked against RoboDK), which agree. No shoulder offset; reach
  1.250 m to the wrist centre, 1.360 m to the flange. At all-zero joints the arm points straight
  up (flange at z = 1.910 m). SI units: m, rad, rad/s.
  PLACEHOLDER SPEEDS: the RX130B's joint speeds were not found; the velocity limits below are the
  RX160's nominal set (165 / 150 / 190 / 295 / 260 / 440 deg/s). Replace them with the real
  values before planning time-critical motion on a real RX130B.
  Collision geometry: simple cylinders sized like the real arm; they become capsules in code
  (hw/robot_model.h). Efforts are unknown and unused (0).
-->
<robot name="rx130b">
  <!-- Visual geometry (the collision shapes themselves), so that ROS viewers (RViz, urdf_viewer)
       show the arm and its gripper; bodyspace reads only the collision elements. -->
  <material name="staubli_yellow"><color rgba="0.96 0.75 0.05 1"/></material>
  <material name="gripper_grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <link name="base_link">
    <visual name="base">
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.25"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="base">
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.25"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <visual name="shoulder">
      <origin xyz="0 0 -0.080" rpy="0 0 0"/>
      <geometry><cylinder radius="0.13" length="0.22"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="shoulder">
      <origin xyz="0 0 -0.080" rpy="0 0 0"/>
      <geometry><cylinder radius="0.13" length="0.22"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <visual name="upper_arm">
      <origin xyz="0 0 0.3125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.525"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="upper_arm">
      <origin xyz="0 0 0.3125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.525"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <visual name="elbow">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.18"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="elbow">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.09" length="0.18"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <visual name="forearm">
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.35"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="forearm">
      <origin xyz="0 0 0.275" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.35"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <visual name="wrist">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.14"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <visual name="flange_disc">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
      <material name="staubli_yellow"/>
    </visual>
    <collision name="flange_disc">
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.550" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -160 .. 160 deg, 165 deg/s (RX160 placeholder speed) -->
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="2.8797932657906435" effort="0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -137.5 .. 137.5 deg, 150 deg/s (RX160 placeholder speed) -->
    <limit lower="-2.399827721492203" upper="2.399827721492203" velocity="2.6179938779914944" effort="0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -142.5 .. 142.5 deg, 190 deg/s (RX160 placeholder speed) -->
    <limit lower="-2.4870941840919194" upper="2.4870941840919194" velocity="3.3161255787892263" effort="0"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -270 .. 270 deg, 295 deg/s (RX160 placeholder speed) -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="5.1487212933832724" effort="0"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.625" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <!-- -105 .. 120 deg, 260 deg/s (RX160 placeholder speed) -->
    <limit lower="-1.8325957145940461" upper="2.0943951023931953" velocity="4.537856055185257" effort="0"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.110" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- -270 .. 270 deg, 440 deg/s (RX160 placeholder speed) -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" velocity="7.67944870877505" effort="0"/>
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
