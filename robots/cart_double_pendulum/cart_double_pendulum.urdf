<?xml version="1.0"?>
<robot name="cart_double_pendulum">
  <mujoco>
    <compiler balanceinertia="true"/>
    <option timestep="0.01"/>
  </mujoco>
  <link name="world"/>
  <link name="cart">
    <inertial><origin xyz="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.4 0.2 0.1"/></geometry><material name="cart"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><geometry><box size="0.4 0.2 0.1"/></geometry></collision>
  </link>
  <link name="pole1">
    <inertial><origin xyz="0 0 0.3"/><mass value="0.1"/>
      <inertia ixx="0.003" iyy="0.003" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.3"/><geometry><cylinder radius="0.02" length="0.6"/></geometry><material name="pole"><color rgba="0.8 0.6 0.4 1"/></material></visual>
    <collision><origin xyz="0 0 0.3"/><geometry><cylinder radius="0.02" length="0.6"/></geometry></collision>
  </link>
  <link name="pole2">
    <inertial><origin xyz="0 0 0.3"/><mass value="0.1"/>
      <inertia ixx="0.003" iyy="0.003" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.3"/><geometry><cylinder radius="0.02" length="0.6"/></geometry><material name="pole"><color rgba="0.8 0.6 0.4 1"/></material></visual>
    <collision><origin xyz="0 0 0.3"/><geometry><cylinder radius="0.02" length="0.6"/></geometry></collision>
  </link>
  <joint name="slider" type="prismatic">
    <parent link="world"/><child link="cart"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="100"/><dynamics damping="0.05"/>
  </joint>
  <joint name="hinge1" type="continuous">
    <parent link="cart"/><child link="pole1"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <dynamics damping="0.05"/>
  </joint>
  <joint name="hinge2" type="continuous">
    <parent link="pole1"/><child link="pole2"/><origin xyz="0 0 0.6"/><axis xyz="0 1 0"/>
    <dynamics damping="0.05"/>
  </joint>
</robot>
