<?xml version="1.0"?>
<!--
  Kuka 361 (IR 361), the robot of Meeussen et al., "Automatic Verification of Contact States
  Taking into Account Manipulator Constraints", modelled from the published
  facts collected in docs/design.md section 7 (KU Leuven / Orocos kinematics code for the "ZXXDWH"
  arm); see SOURCE.txt. Units: metres, radians.

  Kinematics (certain, from the source): joint 1 about the vertical axis; joints 2 and 3 about
  parallel horizontal axes; l1 = 1.020 (base to shoulder), l2 = 0.480 (upper arm), l3 = 0.645
  (forearm to wrist centre), l6 = 0.120 (wrist centre to flange), no offsets; at q = 0 the arm
  points straight up and the flange is at z = 2.265. The axis signs are chosen so that FK
  reproduces the source's wrist-centre formula exactly:
    dWv = l2 cos q2 + l3 cos(q2 + q3),  dWh = l2 sin q2 + l3 sin(q2 + q3),
    P_wrist = (-sin q1 dWh, cos q1 dWh, l1 + dWv).

  UNCERTAIN (marked again where they appear):
  - The wrist. The real arm has a "double-angle" (DWH) wrist; it is modelled here by its
    equivalent spherical ZXZ wrist (joints 4, 5, 6 about z, x, z of the forearm, meeting in the
    wrist centre). The sign conventions of joints 4-6 and the zero of joint 6 are a choice, not
    a published fact.
  - All joint limits: from one source whose author marks them uncertain (degrees):
    +-191, +-117.5, +-137, +-267.5, +-120 (equivalent wrist tilt), +-267.5.
  - Where joint 4 sits along the forearm (0.300 from the elbow here) is a modelling choice; it
    does not change FK (the axis runs along the forearm either way).
  - Every collision shape: invented envelopes (cylinders, boxes) of plausible size, not measured
    from the robot. Good enough for "the arm folded onto itself collides", not for clearances.
  Joint velocity/effort values are placeholders (urdfdom requires them).
-->
<robot name="kuka361">
  <!-- Pedestal. Shape UNCERTAIN (invented). -->
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.35" length="0.5"/></geometry>
    </collision>
  </link>

  <!-- Rotating column with the shoulder housing; its frame is on the floor. Shapes UNCERTAIN. -->
  <link name="link_1">
    <collision>
      <origin xyz="0 0 0.725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.25" length="0.45"/></geometry>
    </collision>
    <collision>
      <!-- shoulder housing around the joint 2 axis (x) -->
      <origin xyz="0 0 1.02" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.16" length="0.44"/></geometry>
    </collision>
  </link>

  <!-- Upper arm, from the shoulder (frame origin) along +z. Shape UNCERTAIN. -->
  <link name="link_2">
    <collision>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <geometry><box size="0.14 0.18 0.40"/></geometry>
    </collision>
  </link>

  <!-- Elbow housing and the non-rolling part of the forearm; frame at the elbow. Shapes UNCERTAIN. -->
  <link name="link_3">
    <collision>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.11" length="0.30"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.25"/></geometry>
    </collision>
  </link>

  <!-- Rolling part of the forearm, up to the wrist. Shape UNCERTAIN. -->
  <link name="link_4">
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.20"/></geometry>
    </collision>
  </link>

  <!-- Wrist knuckle, frame at the wrist centre. Shape UNCERTAIN. -->
  <link name="link_5">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>

  <!-- Flange disk, frame at the wrist centre. Shape UNCERTAIN. -->
  <link name="link_6">
    <collision>
      <origin xyz="0 0 0.105" rpy="0 0 0"/>
      <geometry><cylinder radius="0.063" length="0.03"/></geometry>
    </collision>
  </link>

  <!-- The flange frame, l6 = 0.120 beyond the wrist centre; z along the tool axis. -->
  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- +-191 deg: UNCERTAIN -->
    <limit lower="-3.3335788713091694" upper="3.3335788713091694" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <!-- l1 = 1.020 -->
    <origin xyz="0 0 1.020" rpy="0 0 0"/>
    <!-- -x: q2 > 0 tilts the arm toward +y at q1 = 0, as in the source's formula -->
    <axis xyz="-1 0 0"/>
    <!-- +-117.5 deg: UNCERTAIN -->
    <limit lower="-2.050761871093337" upper="2.050761871093337" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <!-- l2 = 0.480 -->
    <origin xyz="0 0 0.480" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <!-- +-137 deg: UNCERTAIN -->
    <limit lower="-2.3911010752322315" upper="2.3911010752322315" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <!-- position along the forearm: modelling choice (0.300 + 0.345 = l3 = 0.645) -->
    <origin xyz="0 0 0.300" rpy="0 0 0"/>
    <!-- Z of the equivalent ZXZ wrist; sign UNCERTAIN -->
    <axis xyz="0 0 1"/>
    <!-- +-267.5 deg: UNCERTAIN -->
    <limit lower="-4.6687557490848315" upper="4.6687557490848315" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <!-- the wrist centre -->
    <origin xyz="0 0 0.345" rpy="0 0 0"/>
    <!-- X of the equivalent ZXZ wrist; sign UNCERTAIN (chosen like joints 2 and 3) -->
    <axis xyz="-1 0 0"/>
    <!-- +-120 deg, the DWH wrist's equivalent tilt: UNCERTAIN -->
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <!-- Z of the equivalent ZXZ wrist; sign and zero UNCERTAIN -->
    <axis xyz="0 0 1"/>
    <!-- +-267.5 deg: UNCERTAIN -->
    <limit lower="-4.6687557490848315" upper="4.6687557490848315" effort="1000" velocity="1.0"/>
  </joint>

  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <!-- l6 = 0.120 -->
    <origin xyz="0 0 0.120" rpy="0 0 0"/>
  </joint>
</robot>
