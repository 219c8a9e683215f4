<?xml version="1.0"?>
<!-- Exoskeleton subsystem of tawex_pin (paper Table 1): base (frame E1), pan (L1),
     links 1-4 (L2-L5), link joint (L6), end frame E2. Joints 1 and 2 are actuated. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_exo_parts">
  <xacro:macro name="tawex_exo" params="P">
    <xacro:property name="X" value="${P['exo']}"/>
    <xacro:tawex_body name="exo_base" B="${P['bodies']['exo_base']}" V="${P['visuals']['exo_base']}" C="${P['collisions']['exo_base']}"/>
    <xacro:tawex_frame name="E1" parent="exo_base" T="${P['identity']}"/>
    <xacro:tawex_exo_chain X="${X}" P="${P}" i="1"/>
    <xacro:tawex_frame name="E2" parent="exo_link_joint" T="${X['T_7']}"/>
  </xacro:macro>

  <!-- joints 1..6 by recursion: joint i moves body bodies[i] (frame L_i). -->
  <xacro:macro name="tawex_exo_chain" params="X P i">
    <xacro:property name="names" value="${['exo_base', 'exo_pan', 'exo_link1', 'exo_link2', 'exo_link3', 'exo_link4', 'exo_link_joint']}"/>
    <xacro:property name="keys" value="${['exo_base', 'pan', 'link1', 'link2', 'link3', 'link4', 'link_joint']}"/>
    <xacro:property name="ii" value="${int(i)}"/>
    <xacro:tawex_revolute J="${X['joints'][ii - 1]}" parent="${names[ii - 1]}" child="${names[ii]}"/>
    <xacro:tawex_body name="${names[ii]}" B="${P['bodies'][keys[ii]]}" V="${P['visuals'][keys[ii]]}" C="${P['collisions'][keys[ii]]}"/>
    <xacro:tawex_frame name="L${ii}" parent="${names[ii]}" T="${P['identity']}"/>
    <xacro:if value="${ii &lt; 6}">
      <xacro:tawex_exo_chain X="${X}" P="${P}" i="${ii + 1}"/>
    </xacro:if>
  </xacro:macro>

</robot>
