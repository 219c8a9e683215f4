<?xml version="1.0"?>
<!-- Forearm subsystem of tawex_pin: forearm (frame A1), carpal, hand (frame A2).
     Wrist of Eq. 31-33 realised as four revolute joints; the linear coupling
     q_wrist = S(c_a) theta_a is written to the closure side file. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_forearm_parts">
  <xacro:macro name="tawex_forearm" params="P">
    <xacro:property name="W" value="${P['wrist']}"/>
    <xacro:tawex_body name="forearm" B="${P['bodies']['forearm']}" V="${P['visuals']['forearm']}" C="${P['collisions']['forearm']}"/>
    <xacro:tawex_frame name="A1" parent="forearm" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${W['joints'][0]}" parent="forearm" child="wrist_rz1_link"/>
    <xacro:tawex_massless name="wrist_rz1_link"/>
    <xacro:tawex_revolute J="${W['joints'][1]}" parent="wrist_rz1_link" child="carpal"/>
    <xacro:tawex_body name="carpal" B="${P['bodies']['carpal']}" V="${P['visuals']['carpal']}" C="${P['collisions']['carpal']}"/>
    <xacro:tawex_revolute J="${W['joints'][2]}" parent="carpal" child="wrist_rz2_link"/>
    <xacro:tawex_massless name="wrist_rz2_link"/>
    <xacro:tawex_revolute J="${W['joints'][3]}" parent="wrist_rz2_link" child="wrist_rx2_link"/>
    <xacro:tawex_massless name="wrist_rx2_link"/>
    <joint name="hand_mount" type="fixed">
      <parent link="wrist_rx2_link"/>
      <child link="hand"/>
      <origin xyz="${W['T_S3']['xyz']}" rpy="${W['T_S3']['rpy']}"/>
    </joint>
    <xacro:tawex_body name="hand" B="${P['bodies']['hand']}" V="${P['visuals']['hand']}" C="${P['collisions']['hand']}"/>
    <xacro:tawex_frame name="A2" parent="hand" T="${P['identity']}"/>
  </xacro:macro>

</robot>
