<?xml version="1.0"?>
<!-- Forearm-TAWEx assembly of tawex_pin: two floating-base subsystems (paper Sec. 3.1) under
     one world link. The fixtures E1 = A1 and E2 = A2 (Eq. 3) and the optional forearm hold
     (world = A1) are loop closures and live in the closure side file, not in this tree. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_assembly">
  <xacro:arg name="params" default="params.yaml"/>
  <xacro:property name="params" value="$(arg params)"/>
  <xacro:include filename="macros.xacro"/>
  <xacro:include filename="forearm.xacro"/>
  <xacro:include filename="exo.xacro"/>
  <!-- the parameter file; tawex_pin passes the same document in memory as the argument
       params_data (no YAML parse: a third of a render), the xacro command leaves it empty -->
  <xacro:arg name="params_data" default=""/>
  <xacro:property name="P" value="${xacro.arg('params_data') or xacro.load_yaml(params)}"/>
  <xacro:tawex_mujoco_import M="${P['mujoco']}"/>
  <link name="world"/>
  <joint name="forearm_base" type="floating">
    <parent link="world"/>
    <child link="forearm"/>
    <origin xyz="${P['base']['forearm']['xyz']}" rpy="${P['base']['forearm']['rpy']}"/>
  </joint>
  <xacro:tawex_forearm P="${P}"/>
  <joint name="exo_base_joint" type="floating">
    <parent link="world"/>
    <child link="exo_base"/>
    <origin xyz="${P['base']['exo']['xyz']}" rpy="${P['base']['exo']['rpy']}"/>
  </joint>
  <xacro:tawex_exo P="${P}"/>
</robot>
