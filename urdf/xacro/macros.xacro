<?xml version="1.0"?>
<!-- tawex_pin shared xacro macros. Units: metres, radians, kilograms, N m. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_macros">

  <!-- A link with the mass properties of body B (an entry of P['bodies']). -->
  <xacro:macro name="tawex_body" params="name B V C">
    <link name="${name}">
      <inertial>
        <origin xyz="${B['com']}" rpy="${B['rpy']}"/>
        <mass value="${B['mass']}"/>
        <inertia ixx="${B['ixx']}" ixy="${B['ixy']}" ixz="${B['ixz']}"
                 iyy="${B['iyy']}" iyz="${B['iyz']}" izz="${B['izz']}"/>
      </inertial>
      <xacro:tawex_visuals V="${V}"/>
      <xacro:tawex_collisions C="${C}"/>
    </link>
  </xacro:macro>

  <!-- Options of MuJoCo's own URDF importer (ignored by urdfdom, Pinocchio, yourdfpy): keep
       the visuals as geoms, and give massless links (the intermediate wrist links, the frames)
       the tiny mass/inertia MuJoCo needs on moving bodies (docs/urdf.md, "Loading in MuJoCo"). -->
  <xacro:macro name="tawex_mujoco_import" params="M">
    <mujoco>
      <compiler discardvisual="false" boundmass="${M['boundmass']}"
                boundinertia="${M['boundinertia']}"/>
    </mujoco>
  </xacro:macro>

  <!-- A massless link (an intermediate joint frame). -->
  <xacro:macro name="tawex_massless" params="name">
    <link name="${name}"/>
  </xacro:macro>

  <!-- A named frame: massless link fixed to `parent` at placement T ({xyz, rpy}). -->
  <xacro:macro name="tawex_frame" params="name parent T">
    <link name="${name}"/>
    <joint name="${name}_frame" type="fixed">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${T['xyz']}" rpy="${T['rpy']}"/>
    </joint>
  </xacro:macro>

  <!-- A revolute joint J ({name, xyz, rpy, axis, lower, upper, effort, velocity}). -->
  <xacro:macro name="tawex_revolute" params="J parent child">
    <joint name="${J['name']}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${J['xyz']}" rpy="${J['rpy']}"/>
      <axis xyz="${J['axis']}"/>
      <limit lower="${J['lower']}" upper="${J['upper']}" effort="${J['effort']}"
             velocity="${J['velocity']}"/>
      <dynamics damping="${J['damping']}" friction="0"/>
    </joint>
  </xacro:macro>

  <!-- Visual primitives (sizes come from the parameters, no meshes). -->
  <xacro:macro name="tawex_visuals" params="V">
    <xacro:if value="${len(V) > 0}">
      <xacro:tawex_visual_item v="${V[0]}"/>
      <xacro:tawex_visuals V="${V[1:]}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="tawex_visual_item" params="v">
    <visual name="${v['name']}">
      <origin xyz="${v['xyz']}" rpy="${v['rpy']}"/>
      <geometry>
        <xacro:if value="${v['shape'] == 'box'}"><box size="${v['size']}"/></xacro:if>
        <xacro:if value="${v['shape'] == 'cylinder'}">
          <cylinder radius="${v['radius']}" length="${v['length']}"/></xacro:if>
        <xacro:if value="${v['shape'] == 'sphere'}"><sphere radius="${v['radius']}"/></xacro:if>
      </geometry>
      <material name="${v['material']}"><color rgba="${v['rgba']}"/></material>
    </visual>
  </xacro:macro>

  <!-- Collision primitives (tawex_pin.collision_geometry: capsules written as a cylinder and
       two end spheres). -->
  <xacro:macro name="tawex_collisions" params="C">
    <xacro:if value="${len(C) > 0}">
      <xacro:tawex_collision_item c="${C[0]}"/>
      <xacro:tawex_collisions C="${C[1:]}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="tawex_collision_item" params="c">
    <collision name="${c['name']}_collision">
      <origin xyz="${c['xyz']}" rpy="${c['rpy']}"/>
      <geometry>
        <xacro:if value="${c['shape'] == 'box'}"><box size="${c['size']}"/></xacro:if>
        <xacro:if value="${c['shape'] == 'cylinder'}">
          <cylinder radius="${c['radius']}" length="${c['length']}"/></xacro:if>
        <xacro:if value="${c['shape'] == 'sphere'}"><sphere radius="${c['radius']}"/></xacro:if>
      </geometry>
    </collision>
  </xacro:macro>
</robot>
