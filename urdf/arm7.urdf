<?xml version="1.0"?>
<!-- A 7-DOF arm written for soft_skin: seven tubes stacked along z (thin-walled inertia: izz = m r^2, ixx = m (6 r^2 + L^2) / 12), joint axes
     alternating z, y, z, y, z, y, z; a fixed tool frame at the tip. Masses 4.0 ... 1.0 kg. -->
<robot name="arm7">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="6.0"/>
      <inertia ixx="0.0146" ixy="0" ixz="0" iyy="0.0146" iyz="0" izz="0.0192"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="80" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0372" ixy="0" ixz="0" iyy="0.0372" iyz="0" izz="0.0144"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="80" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.03255" ixy="0" ixz="0" iyy="0.03255" iyz="0" izz="0.0126"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.3"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="60" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0241375" ixy="0" ixz="0" iyy="0.0241375" iyz="0" izz="0.009075"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.28"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0201146" ixy="0" ixz="0" iyy="0.0201146" iyz="0" izz="0.0075625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.28"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.28" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="30" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0105667" ixy="0" ixz="0" iyy="0.0105667" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.005075" ixy="0" ixz="0" iyy="0.005075" iyz="0" izz="0.00375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.16"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="10" velocity="2.5"/>
    <dynamics damping="0.05" friction="0.0"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00184583" ixy="0" ixz="0" iyy="0.00184583" iyz="0" izz="0.002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
