<?xml version="1.0" ?>
<!-- generated from urdf/xacro/forearm.urdf.xacro with tawex_pin 0.1.0 (xacro), preset 'paper', template parameters sha256:53042cf04c2f9668. Do not edit: run `tawex urdf -o DIR` -->
<!-- Forearm subsystem alone (root: forearm = A1); load with a free-flyer root joint. -->
<robot name="tawex_forearm">
  <link name="forearm">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.01361 -0.09518000000000001 -0.05404"/>
      <mass value="1.76"/>
      <inertia ixx="0.010859200000000001" ixy="0.000620048" ixz="-3.74e-05" iyy="0.0018004800000000001" iyz="0.000500016" izz="0.01066032"/>
    </inertial>
  </link>
  <link name="A1"/>
  <joint name="A1_frame" type="fixed">
    <parent link="forearm"/>
    <child link="A1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="wrist_rz1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist_rz1_link"/>
    <origin rpy="0 0 0" xyz="-0.0063 0.07 -0.041"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" lower="-0.7853981633974483" upper="0.5235987755982988" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="wrist_rz1_link"/>
  <joint name="wrist_rx1" type="revolute">
    <parent link="wrist_rz1_link"/>
    <child link="carpal"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" lower="-1.4835298641951802" upper="1.4835298641951802" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="carpal">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.01414"/>
      <inertia ixx="1.2726000000000001e-06" ixy="0" ixz="0" iyy="1.2726000000000001e-06" iyz="0" izz="1.2726000000000001e-06"/>
    </inertial>
  </link>
  <joint name="wrist_rz2" type="revolute">
    <parent link="carpal"/>
    <child link="wrist_rz2_link"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" lower="-0.7853981633974483" upper="0.5235987755982988" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="wrist_rz2_link"/>
  <joint name="wrist_rx2" type="revolute">
    <parent link="wrist_rz2_link"/>
    <child link="wrist_rx2_link"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" lower="-1.4835298641951802" upper="1.4835298641951802" velocity="10.0"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="wrist_rx2_link"/>
  <joint name="hand_mount" type="fixed">
    <parent link="wrist_rx2_link"/>
    <child link="hand"/>
    <origin rpy="0 0 0" xyz="0.001 0.062 0.028"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.015380000000000001 0.016489999999999998 -0.028050000000000002"/>
      <mass value="0.656"/>
      <inertia ixx="0.0014819040000000003" ixy="-0.00038198880000000004" ixz="6.73712e-05" iyy="0.0009380800000000001" iyz="0.0001447136" izz="0.002200224"/>
    </inertial>
  </link>
  <link name="A2"/>
  <joint name="A2_frame" type="fixed">
    <parent link="hand"/>
    <child link="A2"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
</robot>
