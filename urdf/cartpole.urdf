<?xml version="1.0"?>
<!-- trpo_ros cart-pole (Barto, Sutton and Anderson 1983): cart on a rail along x
     (prismatic cart_joint), pole hinged about y (continuous pole_joint, 0 = upright).
     Written for trpo_ros from urdf/cartpole.xml (same bodies, joints, inertias): the
     MuJoCo model is what is simulated; this file gives robot_state_publisher, rviz and
     urdfdom the kinematic tree. test/sim/urdf_test.cpp holds the two to the same joints
     (names, types, axes, limits, damping), frames, masses and inertias.
     Conventions: each link frame sits at its joint (MuJoCo body frame moved to the
     joint anchor); joint values equal MuJoCo qpos; capsules are drawn as a cylinder
     and two spheres. URDF requires limits on prismatic joints: +-1000 m stands for an
     unlimited MuJoCo slide, velocity 1000 for "no velocity limit"; effort is the
     actuator force or torque at full control (gear x |ctrl| max), 0 where unactuated. -->
<robot name="cartpole">
  <material name="color0">
    <color rgba="0.3 0.3 0.3 1"/>
  </material>
  <material name="color1">
    <color rgba="0.2 0.4 0.8 1"/>
  </material>
  <material name="color2">
    <color rgba="0.8 0.6 0.4 1"/>
  </material>

  <link name="world">
    <visual>
      <origin xyz="0 0 0" rpy="0 -1.5707963267948963 0"/>
      <geometry><cylinder radius="0.02" length="6"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="-3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="cart_joint" type="prismatic">
    <parent link="world"/>
    <child link="cart"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="cart">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.4 0.2 0.1"/></geometry>
      <material name="color1"/>
    </visual>
  </link>

  <joint name="pole_joint" type="continuous">
    <parent link="cart"/>
    <child link="pole"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="pole">
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.008333333333333333" ixy="0" ixz="0" iyy="0.008333333333333333" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="1"/></geometry>
      <material name="color2"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="color2"/>
    </visual>
    <visual>
      <origin xyz="0 0 1" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="color2"/>
    </visual>
  </link>
</robot>
