<?xml version="1.0"?>
<!-- A simple pendulum written for soft_skin: a 1 kg sphere (r = 0.05 m) on a massless rod,
     its centre 0.5 m below a horizontal pivot (axis y) 1 m above the ground.
     Small-oscillation period: T = 2 pi sqrt((2/5 m r^2 + m d^2) / (m g d)). -->
<robot name="pendulum">
  <link name="base_link"/>
  <joint name="pivot" type="continuous">
    <parent link="base_link"/>
    <child link="bob"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
</robot>
