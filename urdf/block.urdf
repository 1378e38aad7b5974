<?xml version="1.0"?>
<!-- A single 2 kg block (0.2 x 0.2 x 0.1 m) for soft_skin's contact scenes. -->
<robot name="block">
  <link name="block">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00833" ixy="0" ixz="0" iyy="0.00833" iyz="0" izz="0.01333"/>
    </inertial>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
</robot>
