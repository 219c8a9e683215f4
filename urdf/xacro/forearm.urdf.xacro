<?xml version="1.0"?>
<!-- Forearm subsystem alone (root: forearm = A1); load with a free-flyer root joint. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_forearm">
  <xacro:arg name="params" default="params.yaml"/>
  <xacro:property name="params" value="$(arg params)"/>
  <xacro:include filename="macros.xacro"/>
  <xacro:include filename="forearm.xacro"/>
  <!-- the parameter file; tawex_pin passes the same document in memory as the argument
       params_data (no YAML parse: a third of a render), the xacro command leaves it empty -->
  <xacro:arg name="params_data" default=""/>
  <xacro:property name="P" value="${xacro.arg('params_data') or xacro.load_yaml(params)}"/>
  <xacro:tawex_mujoco_import M="${P['mujoco']}"/>
  <xacro:tawex_forearm P="${P}"/>
</robot>
