<?xml version="1.0"?>
<!-- A 0.2 kg box (0.05 x 0.04 x 0.06 m) for soft_skin's grasp scene. -->
<robot name="grasp_box">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="8.667e-5" ixy="0" ixz="0" iyy="1.0167e-4" iyz="0" izz="6.833e-5"/>
    </inertial>
    <collision><geometry><box size="0.05 0.04 0.06"/></geometry></collision>
  </link>
</robot>
