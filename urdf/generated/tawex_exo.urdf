<?xml version="1.0" ?>
<!-- generated from urdf/xacro/exo.urdf.xacro with tawex_pin 0.1.0 (xacro), preset 'paper', template parameters sha256:8837eae66cba527b. Do not edit: run `tawex urdf -o DIR` -->
<!-- Exoskeleton subsystem alone (root: exo_base = E1); load with a free-flyer root joint. -->
<robot name="tawex_exo">
  <mujoco>
    <compiler boundinertia="1e-12" boundmass="1e-09" discardvisual="false"/>
  </mujoco>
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
