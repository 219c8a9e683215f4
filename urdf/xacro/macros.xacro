<?xml version="1.0"?>
<!-- tawex_pin shared xacro macros. Units: metres, radians, kilograms, N m.

     Layout: inside a macro body the line breaks sit inside the tags ("<a\n  ><b/></a\n>"), so
     the body has no whitespace text between its elements. xacro deep-copies and walks every
     node of a body at each call (188 calls per assembly render), and those whitespace nodes,
     which never reach the output, took a quarter of a render. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_macros">

  <!-- A link with the mass properties of body B (an entry of P['bodies']), its visuals V and
       its collision items C. -->
  <xacro:macro name="tawex_body" params="name B V C"
    ><link name="${name}"
      ><inertial
        ><origin xyz="${B['com']}" rpy="${B['rpy']}"
        /><mass value="${B['mass']}"
        /><inertia ixx="${B['ixx']}" ixy="${B['ixy']}" ixz="${B['ixz']}"
                   iyy="${B['iyy']}" iyz="${B['iyz']}" izz="${B['izz']}"
      /></inertial
      ><xacro:if value="${V}"><xacro:tawex_visuals V="${V}"/></xacro:if
      ><xacro:if value="${C}"><xacro:tawex_collisions C="${C}"/></xacro:if
    ></link
  ></xacro:macro>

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
  <xacro:macro name="tawex_massless" params="name"><link name="${name}"/></xacro:macro>

  <!-- A named frame: massless link fixed to `parent` at placement T ({xyz, rpy}). -->
  <xacro:macro name="tawex_frame" params="name parent T"
    ><link name="${name}"
    /><joint name="${name}_frame" type="fixed"
      ><parent link="${parent}"
      /><child link="${name}"
      /><origin xyz="${T['xyz']}" rpy="${T['rpy']}"
    /></joint
  ></xacro:macro>

  <!-- A revolute joint J ({name, xyz, rpy, axis, lower, upper, effort, velocity}). -->
  <xacro:macro name="tawex_revolute" params="J parent child"
    ><joint name="${J['name']}" type="revolute"
      ><parent link="${parent}"
      /><child link="${child}"
      /><origin xyz="${J['xyz']}" rpy="${J['rpy']}"
      /><axis xyz="${J['axis']}"
      /><limit lower="${J['lower']}" upper="${J['upper']}" effort="${J['effort']}"
               velocity="${J['velocity']}"
      /><dynamics damping="${J['damping']}" friction="0"
    /></joint
  ></xacro:macro>

  <!-- Visual primitives (sizes come from the parameters, no meshes): the visual V[0], then
       the rest of the non-empty list V by recursion. -->
  <xacro:macro name="tawex_visuals" params="V"
    ><visual name="${V[0]['name']}"
      ><origin xyz="${V[0]['xyz']}" rpy="${V[0]['rpy']}"
      /><geometry><xacro:call macro="tawex_${V[0]['shape']}" g="${V[0]}"/></geometry
      ><material name="${V[0]['material']}"><color rgba="${V[0]['rgba']}"/></material
    ></visual
    ><xacro:if value="${V[1:]}"><xacro:tawex_visuals V="${V[1:]}"/></xacro:if
  ></xacro:macro>

  <!-- Collision primitives (tawex_pin.collision_geometry: capsules written as a cylinder and
       two end spheres): the item C[0], then the rest of the non-empty list C by recursion. -->
  <xacro:macro name="tawex_collisions" params="C"
    ><collision name="${C[0]['name']}_collision"
      ><origin xyz="${C[0]['xyz']}" rpy="${C[0]['rpy']}"
      /><geometry><xacro:call macro="tawex_${C[0]['shape']}" g="${C[0]}"/></geometry
    ></collision
    ><xacro:if value="${C[1:]}"><xacro:tawex_collisions C="${C[1:]}"/></xacro:if
  ></xacro:macro>

  <!-- The geometry of a visual or collision item g, by its shape (xacro:call tawex_<shape>). -->
  <xacro:macro name="tawex_box" params="g"><box size="${g['size']}"/></xacro:macro>
  <xacro:macro name="tawex_cylinder" params="g"
    ><cylinder radius="${g['radius']}" length="${g['length']}"
  /></xacro:macro>
  <xacro:macro name="tawex_sphere" params="g"><sphere radius="${g['radius']}"/></xacro:macro>
</robot>
