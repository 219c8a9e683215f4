<?xml version="1.0" ?>
<!-- generated from urdf/xacro/forearm.urdf.xacro with tawex_pin 0.1.0 (xacro), preset 'paper', template parameters sha256:8837eae66cba527b. Do not edit: run `tawex urdf -o DIR` -->
<!-- Forearm subsystem alone (root: forearm = A1); load with a free-flyer root joint. -->
<robot name="tawex_forearm">
  <mujoco>
    <compiler boundinertia="1e-12" boundmass="1e-09" discardvisual="false"/>
  </mujoco>
  <link name="forearm">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.01361 -0.09518000000000001 -0.05404"/>
      <mass value="1.76"/>
      <inertia ixx="0.010859200000000001" ixy="0.000620048" ixz="-3.74e-05" iyy="0.0018004800000000001" iyz="0.000500016" izz="0.01066032"/>
    </inertial>
    <visual name="forearm_0">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 0.052500000000000005 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.022490000000000003"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="forearm_1">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 0.017500000000000016 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.02483"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="forearm_2">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.017499999999999988 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.026390000000000004"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="forearm_3">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.05249999999999998 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.027170000000000003"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="forearm_4">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.08749999999999997 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.027950000000000006"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="forearm_5">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.12249999999999997 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.028730000000000006"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="A1_pad">
      <origin rpy="0 0 0" xyz="0 0 -0.01175"/>
      <geometry>
        <box size="0.045 0.045 0.0225"/>
      </geometry>
      <material name="tawex_pad">
        <color rgba="0.28 0.28 0.3 1.0"/>
      </material>
    </visual>
    <visual name="A1_imu">
      <origin rpy="0 0 0" xyz="0 0 0.0022500000000000003"/>
      <geometry>
        <box size="0.02 0.016 0.0055"/>
      </geometry>
      <material name="tawex_imu">
        <color rgba="0.1 0.62 0.3 1.0"/>
      </material>
    </visual>
    <visual name="A1_axis_x">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.01 0 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_x">
        <color rgba="0.9 0.1 0.1 1.0"/>
      </material>
    </visual>
    <visual name="A1_axis_y">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.01 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_y">
        <color rgba="0.1 0.75 0.1 1.0"/>
      </material>
    </visual>
    <visual name="A1_axis_z">
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_z">
        <color rgba="0.1 0.1 0.9 1.0"/>
      </material>
    </visual>
    <collision name="forearm_0_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 0.052500000000000005 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.022490000000000003"/>
      </geometry>
    </collision>
    <collision name="forearm_1_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 0.017500000000000016 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.02483"/>
      </geometry>
    </collision>
    <collision name="forearm_2_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.017499999999999988 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.026390000000000004"/>
      </geometry>
    </collision>
    <collision name="forearm_3_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.05249999999999998 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.027170000000000003"/>
      </geometry>
    </collision>
    <collision name="forearm_4_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.08749999999999997 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.027950000000000006"/>
      </geometry>
    </collision>
    <collision name="forearm_5_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="-0.0063 -0.12249999999999997 -0.041"/>
      <geometry>
        <cylinder length="0.035699999999999996" radius="0.028730000000000006"/>
      </geometry>
    </collision>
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
    <visual name="wrist_0">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.0206804"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <collision name="wrist_0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.0206804"/>
      </geometry>
    </collision>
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
    <visual name="palm">
      <origin rpy="0 0 0" xyz="0 -0.012999999999999998 -0.021"/>
      <geometry>
        <box size="0.08 0.09 0.03"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="fingers">
      <origin rpy="0 0 0" xyz="0 0.07100000000000001 -0.020000000000000004"/>
      <geometry>
        <box size="0.074 0.08199999999999999 0.02"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="thumb">
      <origin rpy="0 0 0" xyz="-0.047 -0.018499999999999996 -0.023"/>
      <geometry>
        <box size="0.021999999999999992 0.05500000000000001 0.022"/>
      </geometry>
      <material name="tawex_skin">
        <color rgba="0.93 0.72 0.58 1.0"/>
      </material>
    </visual>
    <visual name="A2_pad">
      <origin rpy="0 0 0" xyz="0 0 -0.0032500000000000003"/>
      <geometry>
        <box size="0.045 0.04 0.0055"/>
      </geometry>
      <material name="tawex_pad">
        <color rgba="0.28 0.28 0.3 1.0"/>
      </material>
    </visual>
    <visual name="A2_imu">
      <origin rpy="0 0 0" xyz="0 0 0.0022500000000000003"/>
      <geometry>
        <box size="0.02 0.016 0.0055"/>
      </geometry>
      <material name="tawex_imu">
        <color rgba="0.1 0.62 0.3 1.0"/>
      </material>
    </visual>
    <visual name="A2_axis_x">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.01 0 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_x">
        <color rgba="0.9 0.1 0.1 1.0"/>
      </material>
    </visual>
    <visual name="A2_axis_y">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.01 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_y">
        <color rgba="0.1 0.75 0.1 1.0"/>
      </material>
    </visual>
    <visual name="A2_axis_z">
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_z">
        <color rgba="0.1 0.1 0.9 1.0"/>
      </material>
    </visual>
    <collision name="palm_collision">
      <origin rpy="0 0 0" xyz="0 -0.012999999999999998 -0.021"/>
      <geometry>
        <box size="0.08 0.09 0.03"/>
      </geometry>
    </collision>
    <collision name="fingers_collision">
      <origin rpy="0 0 0" xyz="0 0.07100000000000001 -0.020000000000000004"/>
      <geometry>
        <box size="0.074 0.08199999999999999 0.02"/>
      </geometry>
    </collision>
    <collision name="thumb_collision">
      <origin rpy="0 0 0" xyz="-0.047 -0.018499999999999996 -0.023"/>
      <geometry>
        <box size="0.021999999999999992 0.05500000000000001 0.022"/>
      </geometry>
    </collision>
  </link>
  <link name="A2"/>
  <joint name="A2_frame" type="fixed">
    <parent link="hand"/>
    <child link="A2"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
</robot>
