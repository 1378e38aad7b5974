<?xml version="1.0"?>
<!-- The octopus for soft_skin (paper section 5): a two-element head (mantle above, body below)
     and six tentacles of four elements each, spread every 60 degrees and hanging down at 30
     degrees from vertical; revolute joints alternate between bending out and sideways.
     Float it in scenes (it is thrown up). -->
<robot name="octopus">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00243333" ixy="0" ixz="0" iyy="0.00243333" iyz="0" izz="0.0032"/>
    </inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.08" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.08" length="0.1"/></geometry></collision>
  </link>
  <joint name="neck" type="revolute">
    <parent link="body"/>
    <child link="mantle"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="mantle">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.001715" ixy="0" ixz="0" iyy="0.001715" iyz="0" izz="0.00147"/>
    </inertial>
    <visual><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.07" length="0.14"/></geometry></visual>
    <collision><origin xyz="0 0 0.07"/><geometry><cylinder radius="0.07" length="0.14"/></geometry></collision>
  </link>
  <joint name="tentacle1_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle1_1"/>
    <origin xyz="0.075 0 0" rpy="0 2.61799388 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle1_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle1_2_joint" type="revolute">
    <parent link="tentacle1_1"/>
    <child link="tentacle1_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle1_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle1_3_joint" type="revolute">
    <parent link="tentacle1_2"/>
    <child link="tentacle1_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle1_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle1_4_joint" type="revolute">
    <parent link="tentacle1_3"/>
    <child link="tentacle1_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle1_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
  <joint name="tentacle2_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle2_1"/>
    <origin xyz="0.0375 0.0649519 0" rpy="0 2.61799388 1.04719755"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle2_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle2_2_joint" type="revolute">
    <parent link="tentacle2_1"/>
    <child link="tentacle2_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle2_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle2_3_joint" type="revolute">
    <parent link="tentacle2_2"/>
    <child link="tentacle2_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle2_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle2_4_joint" type="revolute">
    <parent link="tentacle2_3"/>
    <child link="tentacle2_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle2_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
  <joint name="tentacle3_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle3_1"/>
    <origin xyz="-0.0375 0.0649519 0" rpy="0 2.61799388 2.0943951"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle3_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle3_2_joint" type="revolute">
    <parent link="tentacle3_1"/>
    <child link="tentacle3_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle3_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle3_3_joint" type="revolute">
    <parent link="tentacle3_2"/>
    <child link="tentacle3_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle3_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle3_4_joint" type="revolute">
    <parent link="tentacle3_3"/>
    <child link="tentacle3_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle3_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
  <joint name="tentacle4_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle4_1"/>
    <origin xyz="-0.075 9.18485e-18 0" rpy="0 2.61799388 3.14159265"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle4_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle4_2_joint" type="revolute">
    <parent link="tentacle4_1"/>
    <child link="tentacle4_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle4_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle4_3_joint" type="revolute">
    <parent link="tentacle4_2"/>
    <child link="tentacle4_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle4_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle4_4_joint" type="revolute">
    <parent link="tentacle4_3"/>
    <child link="tentacle4_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle4_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
  <joint name="tentacle5_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle5_1"/>
    <origin xyz="-0.0375 -0.0649519 0" rpy="0 2.61799388 4.1887902"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle5_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle5_2_joint" type="revolute">
    <parent link="tentacle5_1"/>
    <child link="tentacle5_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle5_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle5_3_joint" type="revolute">
    <parent link="tentacle5_2"/>
    <child link="tentacle5_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle5_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle5_4_joint" type="revolute">
    <parent link="tentacle5_3"/>
    <child link="tentacle5_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle5_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
  <joint name="tentacle6_1_joint" type="revolute">
    <parent link="body"/>
    <child link="tentacle6_1"/>
    <origin xyz="0.0375 -0.0649519 0" rpy="0 2.61799388 5.23598776"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle6_1">
    <inertial>
      <origin xyz="0 0 0.061" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="0.00013975" ixy="0" ixz="0" iyy="0.00013975" iyz="0" izz="3.75e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></visual>
    <collision><origin xyz="0 0 0.061"/><geometry><cylinder radius="0.025" length="0.11"/></geometry></collision>
  </link>
  <joint name="tentacle6_2_joint" type="revolute">
    <parent link="tentacle6_1"/>
    <child link="tentacle6_2"/>
    <origin xyz="0 0 0.122" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle6_2">
    <inertial>
      <origin xyz="0 0 0.056" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="8.49225e-05" ixy="0" ixz="0" iyy="8.49225e-05" iyz="0" izz="1.9845e-05"/>
    </inertial>
    <visual><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.056"/><geometry><cylinder radius="0.021" length="0.1"/></geometry></collision>
  </link>
  <joint name="tentacle6_3_joint" type="revolute">
    <parent link="tentacle6_2"/>
    <child link="tentacle6_3"/>
    <origin xyz="0 0 0.112" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle6_3">
    <inertial>
      <origin xyz="0 0 0.051" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="4.4835e-05" ixy="0" ixz="0" iyy="4.4835e-05" iyz="0" izz="8.67e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.017" length="0.09"/></geometry></collision>
  </link>
  <joint name="tentacle6_4_joint" type="revolute">
    <parent link="tentacle6_3"/>
    <child link="tentacle6_4"/>
    <origin xyz="0 0 0.102" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.9" upper="0.9" effort="20" velocity="5"/>
    <dynamics damping="0.01"/>
  </joint>
  <link name="tentacle6_4">
    <inertial>
      <origin xyz="0 0 0.046" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="2.30233e-05" ixy="0" ixz="0" iyy="2.30233e-05" iyz="0" izz="3.38e-06"/>
    </inertial>
    <visual><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></visual>
    <collision><origin xyz="0 0 0.046"/><geometry><cylinder radius="0.013" length="0.08"/></geometry></collision>
  </link>
</robot>
