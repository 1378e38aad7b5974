<?xml version="1.0"?>
<!-- An articulated skittle for soft_skin (paper section 5, bowling): four elements stacked
     along z (foot, belly, neck, head) on revolute joints about x and y, so that a head-on
     hit crumples it at its articulations. 1.4 kg, 0.35 m tall. Float it in scenes. -->
<robot name="skittle">
  <link name="foot">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00042" ixy="0" ixz="0" iyy="0.00042" iyz="0" izz="0.00036"/>
    </inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.04" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.04" length="0.08"/></geometry></collision>
  </link>
  <joint name="foot_belly" type="revolute">
    <parent link="foot"/>
    <child link="belly"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="belly">
    <inertial>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00117375" ixy="0" ixz="0" iyy="0.00117375" iyz="0" izz="0.0009075"/>
    </inertial>
    <visual><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.055" length="0.12"/></geometry></visual>
    <collision><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.055" length="0.12"/></geometry></collision>
  </link>
  <joint name="belly_neck" type="revolute">
    <parent link="belly"/>
    <child link="neck"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.000103438" ixy="0" ixz="0" iyy="0.000103438" iyz="0" izz="4.6875e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.025" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.025" length="0.08"/></geometry></collision>
  </link>
  <joint name="neck_head" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000142917" ixy="0" ixz="0" iyy="0.000142917" iyz="0" izz="0.0001225"/>
    </inertial>
    <visual><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.035" length="0.07"/></geometry></visual>
    <collision><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.035" length="0.07"/></geometry></collision>
  </link>
</robot>
