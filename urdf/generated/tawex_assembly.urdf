<?xml version="1.0" ?>
<!-- generated from urdf/xacro/assembly.urdf.xacro with tawex_pin 0.1.0 (xacro), preset 'paper', template parameters sha256:8837eae66cba527b. Do not edit: run `tawex urdf -o DIR` -->
<!-- Forearm-TAWEx assembly of tawex_pin: two floating-base subsystems (paper Sec. 3.1) under
     one world link. The fixtures E1 = A1 and E2 = A2 (Eq. 3) and the optional forearm hold
     (world = A1) are loop closures and live in the closure side file, not in this tree. -->
<robot name="tawex_assembly">
  <mujoco>
    <compiler boundinertia="1e-12" boundmass="1e-09" discardvisual="false"/>
  </mujoco>
  <link name="world"/>
  <joint name="forearm_base" type="floating">
    <parent link="world"/>
    <child link="forearm"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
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
  <joint name="exo_base_joint" type="floating">
    <parent link="world"/>
    <child link="exo_base"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="exo_base">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0526 -0.00037 -0.02291"/>
      <mass value="0.14"/>
      <inertia ixx="6.7004e-05" ixy="2.8000000000000003e-06" ixz="9.1e-06" iyy="0.00013599600000000002" iyz="-1.9502000000000004e-06" izz="0.00013700400000000003"/>
    </inertial>
    <visual name="bar_0">
      <origin rpy="0 -1.5707963267948966 -0.1746721990082397" xyz="-0.034 0.006 0"/>
      <geometry>
        <box size="0.004 0.009 0.06905070600652828"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="actuator_1">
      <origin rpy="0 0 0" xyz="-0.068 0.012 -0.008"/>
      <geometry>
        <cylinder length="0.02" radius="0.012"/>
      </geometry>
      <material name="tawex_actuator">
        <color rgba="0.14 0.14 0.16 1.0"/>
      </material>
    </visual>
    <visual name="E1_axis_x">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.01 0 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_x">
        <color rgba="0.9 0.1 0.1 1.0"/>
      </material>
    </visual>
    <visual name="E1_axis_y">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.01 0"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_y">
        <color rgba="0.1 0.75 0.1 1.0"/>
      </material>
    </visual>
    <visual name="E1_axis_z">
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_z">
        <color rgba="0.1 0.1 0.9 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_0_collision">
      <origin rpy="0 -1.5707963267948966 -0.1746721990082397" xyz="-0.034 0.006 0"/>
      <geometry>
        <cylinder length="0.06905070600652828" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_0_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_0_end1_collision">
      <origin rpy="0 0 0" xyz="-0.068 0.012 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="actuator_1_collision">
      <origin rpy="0 0 0" xyz="-0.068 0.012 -0.008"/>
      <geometry>
        <cylinder length="0.02" radius="0.012"/>
      </geometry>
    </collision>
  </link>
  <link name="E1"/>
  <joint name="E1_frame" type="fixed">
    <parent link="exo_base"/>
    <child link="E1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint1" type="revolute">
    <parent link="exo_base"/>
    <child link="exo_pan"/>
    <origin rpy="0 0 0" xyz="-0.068 0.012 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.5" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_pan">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0030800000000000003 -0.010539999999999999 0.019629999999999998"/>
      <mass value="0.092"/>
      <inertia ixx="2.08564e-05" ixy="-1.0258e-06" ixz="-2.8667199999999996e-07" iyy="1.68452e-05" iyz="-9.090520000000001e-07" izz="2.27976e-05"/>
    </inertial>
    <visual name="bar_1">
      <origin rpy="0 0 0" xyz="0 0 0.01075"/>
      <geometry>
        <box size="0.004 0.009 0.0215"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="actuator_2">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0.0215"/>
      <geometry>
        <cylinder length="0.02" radius="0.012"/>
      </geometry>
      <material name="tawex_actuator">
        <color rgba="0.14 0.14 0.16 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_1_collision">
      <origin rpy="0 0 0" xyz="0 0 0.01075"/>
      <geometry>
        <cylinder length="0.0215" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_1_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_1_end1_collision">
      <origin rpy="0 0 0" xyz="0 0 0.0215"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="actuator_2_collision">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0.0215"/>
      <geometry>
        <cylinder length="0.02" radius="0.012"/>
      </geometry>
    </collision>
  </link>
  <link name="L1"/>
  <joint name="L1_frame" type="fixed">
    <parent link="exo_pan"/>
    <child link="L1"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint2" type="revolute">
    <parent link="exo_pan"/>
    <child link="exo_link1"/>
    <origin rpy="0 0 0" xyz="0 0 0.0215"/>
    <axis xyz="1 0 0"/>
    <limit effort="1.5" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_link1">
    <inertial>
      <origin rpy="0 0 0" xyz="0.02042 0.048049999999999995 0"/>
      <mass value="0.028"/>
      <inertia ixx="4.172e-05" ixy="-5.4208e-06" ixz="-8.0332e-06" iyy="3.1192e-05" iyz="-1.89784e-05" izz="1.58816e-05"/>
    </inertial>
    <visual name="bar_2">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.06 0"/>
      <geometry>
        <box size="0.004 0.009 0.12"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_2_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.06 0"/>
      <geometry>
        <cylinder length="0.12" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_2_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_2_end1_collision">
      <origin rpy="0 0 0" xyz="0 0.12 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
  </link>
  <link name="L2"/>
  <joint name="L2_frame" type="fixed">
    <parent link="exo_link1"/>
    <child link="L2"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint3" type="revolute">
    <parent link="exo_link1"/>
    <child link="exo_link2"/>
    <origin rpy="0 0 0" xyz="0 0.12 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_link2">
    <inertial>
      <origin rpy="0 0 0" xyz="0.03456 0.06 0"/>
      <mass value="0.032"/>
      <inertia ixx="6.9408e-05" ixy="-4.8512e-06" ixz="1.06176e-05" iyy="5.9520000000000006e-05" iyz="2.60416e-05" izz="1.54016e-05"/>
    </inertial>
    <visual name="bar_3">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.06 0"/>
      <geometry>
        <box size="0.004 0.009 0.12"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="joint_3">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
      <material name="tawex_exo_joint">
        <color rgba="0.74 0.76 0.8 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_3_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.06 0"/>
      <geometry>
        <cylinder length="0.12" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_3_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_3_end1_collision">
      <origin rpy="0 0 0" xyz="0 0.12 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="joint_3_collision">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
    </collision>
  </link>
  <link name="L3"/>
  <joint name="L3_frame" type="fixed">
    <parent link="exo_link2"/>
    <child link="L3"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint4" type="revolute">
    <parent link="exo_link2"/>
    <child link="exo_link3"/>
    <origin rpy="0 0 0" xyz="0 0.12 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="0" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_link3">
    <inertial>
      <origin rpy="0 0 0" xyz="0.00906 0.00828 0"/>
      <mass value="0.012"/>
      <inertia ixx="6.8184e-07" ixy="2.4132e-07" ixz="1.16988e-10" iyy="1.956e-06" iyz="-2.8272e-11" izz="2.1312e-06"/>
    </inertial>
    <visual name="bar_4">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.015 0"/>
      <geometry>
        <box size="0.004 0.009 0.03"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="joint_4">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
      <material name="tawex_exo_joint">
        <color rgba="0.74 0.76 0.8 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_4_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0.015 0"/>
      <geometry>
        <cylinder length="0.03" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_4_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_4_end1_collision">
      <origin rpy="0 0 0" xyz="0 0.03 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="joint_4_collision">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
    </collision>
  </link>
  <link name="L4"/>
  <joint name="L4_frame" type="fixed">
    <parent link="exo_link3"/>
    <child link="L4"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint5" type="revolute">
    <parent link="exo_link3"/>
    <child link="exo_link4"/>
    <origin rpy="0 0 0" xyz="0 0.03 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_link4">
    <inertial>
      <origin rpy="0 0 0" xyz="0.00172 -0.00449 -0.01065"/>
      <mass value="0.018"/>
      <inertia ixx="2.8836e-06" ixy="7.7436e-09" ixz="-7.3962e-07" iyy="2.6874e-06" iyz="-4.2858e-07" izz="2.9807999999999995e-06"/>
    </inertial>
    <visual name="bar_5">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.005 0 0"/>
      <geometry>
        <box size="0.004 0.009 0.01"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="joint_5">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
      <material name="tawex_exo_joint">
        <color rgba="0.74 0.76 0.8 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_5_collision">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.005 0 0"/>
      <geometry>
        <cylinder length="0.01" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_5_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_5_end1_collision">
      <origin rpy="0 0 0" xyz="0.01 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="joint_5_collision">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 0 0"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
    </collision>
  </link>
  <link name="L5"/>
  <joint name="L5_frame" type="fixed">
    <parent link="exo_link4"/>
    <child link="L5"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <joint name="exo_joint6" type="revolute">
    <parent link="exo_link4"/>
    <child link="exo_link_joint"/>
    <origin rpy="0 0 0" xyz="0.01 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" lower="-3.141592653589793" upper="3.141592653589793" velocity="6.0"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>
  <link name="exo_link_joint">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00132 -0.01835 -0.00232"/>
      <mass value="0.03"/>
      <inertia ixx="6.7799999999999995e-06" ixy="4.6169999999999996e-07" ixz="4.95e-14" iyy="9.318e-06" iyz="-1.9278e-13" izz="1.5501e-05"/>
    </inertial>
    <visual name="bar_6">
      <origin rpy="3.141592653589793 -1.4056476493802699 -1.5707963267948966" xyz="0 -0.015 -0.0025"/>
      <geometry>
        <box size="0.004 0.009 0.0304138126514911"/>
      </geometry>
      <material name="tawex_exo_bar">
        <color rgba="0.16 0.38 0.82 1.0"/>
      </material>
    </visual>
    <visual name="joint_6">
      <origin rpy="0 0 0" xyz="0 0 0.005600000000000001"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
      <material name="tawex_exo_joint">
        <color rgba="0.74 0.76 0.8 1.0"/>
      </material>
    </visual>
    <visual name="E2_axis_x">
      <origin rpy="1.5707963267948966 0 1.5707963267948966" xyz="0.01 -0.03 -0.005"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_x">
        <color rgba="0.9 0.1 0.1 1.0"/>
      </material>
    </visual>
    <visual name="E2_axis_y">
      <origin rpy="-1.5707963267948966 0 0" xyz="0 -0.019999999999999997 -0.005"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_y">
        <color rgba="0.1 0.75 0.1 1.0"/>
      </material>
    </visual>
    <visual name="E2_axis_z">
      <origin rpy="0 0 0" xyz="0 -0.03 0.005"/>
      <geometry>
        <box size="0.002 0.002 0.02"/>
      </geometry>
      <material name="tawex_axis_z">
        <color rgba="0.1 0.1 0.9 1.0"/>
      </material>
    </visual>
    <collision name="capsule_bar_6_collision">
      <origin rpy="3.141592653589793 -1.4056476493802699 -1.5707963267948966" xyz="0 -0.015 -0.0025"/>
      <geometry>
        <cylinder length="0.0304138126514911" radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_6_end0_collision">
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="capsule_bar_6_end1_collision">
      <origin rpy="0 0 0" xyz="0 -0.03 -0.004999999999999999"/>
      <geometry>
        <sphere radius="0.004924428900898052"/>
      </geometry>
    </collision>
    <collision name="joint_6_collision">
      <origin rpy="0 0 0" xyz="0 0 0.005600000000000001"/>
      <geometry>
        <cylinder length="0.014" radius="0.0055"/>
      </geometry>
    </collision>
  </link>
  <link name="L6"/>
  <joint name="L6_frame" type="fixed">
    <parent link="exo_link_joint"/>
    <child link="L6"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="E2"/>
  <joint name="E2_frame" type="fixed">
    <parent link="exo_link_joint"/>
    <child link="E2"/>
    <origin rpy="0 0 0" xyz="0 -0.03 -0.005"/>
  </joint>
</robot>
