<?xml version="1.0"?>
<!-- Exoskeleton subsystem of tawex_pin (paper Table 1): base (frame E1), pan (L1),
     links 1-4 (L2-L5), link joint (L6), end frame E2. Joints 1 and 2 are actuated. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="tawex_exo_parts">
  <!-- joint i (X['joints'][i - 1]) moves body i (frame L_i), written out: one macro call
       each instead of a recursion over i (a call, a condition and three properties per i) -->
  <xacro:macro name="tawex_exo" params="P">
    <xacro:property name="X" value="${P['exo']}"/>
    <xacro:tawex_body name="exo_base" B="${P['bodies']['exo_base']}" V="${P['visuals']['exo_base']}" C="${P['collisions']['exo_base']}"/>
    <xacro:tawex_frame name="E1" parent="exo_base" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][0]}" parent="exo_base" child="exo_pan"/>
    <xacro:tawex_body name="exo_pan" B="${P['bodies']['pan']}" V="${P['visuals']['pan']}" C="${P['collisions']['pan']}"/>
    <xacro:tawex_frame name="L1" parent="exo_pan" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][1]}" parent="exo_pan" child="exo_link1"/>
    <xacro:tawex_body name="exo_link1" B="${P['bodies']['link1']}" V="${P['visuals']['link1']}" C="${P['collisions']['link1']}"/>
    <xacro:tawex_frame name="L2" parent="exo_link1" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][2]}" parent="exo_link1" child="exo_link2"/>
    <xacro:tawex_body name="exo_link2" B="${P['bodies']['link2']}" V="${P['visuals']['link2']}" C="${P['collisions']['link2']}"/>
    <xacro:tawex_frame name="L3" parent="exo_link2" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][3]}" parent="exo_link2" child="exo_link3"/>
    <xacro:tawex_body name="exo_link3" B="${P['bodies']['link3']}" V="${P['visuals']['link3']}" C="${P['collisions']['link3']}"/>
    <xacro:tawex_frame name="L4" parent="exo_link3" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][4]}" parent="exo_link3" child="exo_link4"/>
    <xacro:tawex_body name="exo_link4" B="${P['bodies']['link4']}" V="${P['visuals']['link4']}" C="${P['collisions']['link4']}"/>
    <xacro:tawex_frame name="L5" parent="exo_link4" T="${P['identity']}"/>
    <xacro:tawex_revolute J="${X['joints'][5]}" parent="exo_link4" child="exo_link_joint"/>
    <xacro:tawex_body name="exo_link_joint" B="${P['bodies']['link_joint']}" V="${P['visuals']['link_joint']}" C="${P['collisions']['link_joint']}"/>
    <xacro:tawex_frame name="L6" parent="exo_link_joint" T="${P['identity']}"/>
    <xacro:tawex_frame name="E2" parent="exo_link_joint" T="${X['T_7']}"/>
  </xacro:macro>

</robot>
