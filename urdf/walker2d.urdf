<?xml version="1.0"?>
<!-- trpo_ros walker2d: planar biped in the x-z plane. The planar root is rootx
     (prismatic, x) -> rootz (prismatic, z; the value is the torso height) -> rooty
     (continuous, pitch) between massless links rooted at world.
     Written for trpo_ros from urdf/walker2d.xml (same bodies, joints, inertias): the
     MuJoCo model is what is simulated; this file gives robot_state_publisher, rviz and
     urdfdom the kinematic tree. test/sim/urdf_test.cpp holds the two to the same joints
     (names, types, axes, limits, damping), frames, masses and inertias.
     Conventions: each link frame sits at its joint (MuJoCo body frame moved to the
     joint anchor); joint values equal MuJoCo qpos; capsules are drawn as a cylinder
     and two spheres. URDF requires limits on prismatic joints: +-1000 m stands for an
     unlimited MuJoCo slide, velocity 1000 for "no velocity limit"; effort is the
     actuator force or torque at full control (gear x |ctrl| max), 0 where unactuated. -->
<robot name="walker2d">
  <material name="color0">
    <color rgba="0.8 0.6 0.4 1"/>
  </material>
  <material name="color1">
    <color rgba="0.7 0.3 0.6 1"/>
  </material>

  <link name="world"/>

  <link name="rootx_link"/>

  <joint name="rootx" type="prismatic">
    <parent link="world"/>
    <child link="rootx_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="rootz_link"/>

  <joint name="rootz" type="prismatic">
    <parent link="rootx_link"/>
    <child link="rootz_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="rooty" type="continuous">
    <parent link="rootz_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.665191429188093"/>
      <inertia ixx="0.06924593807287505" ixy="0" ixz="0" iyy="0.06924593807287505" iyz="0" izz="0.004450589592585542"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.4"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="thigh_joint" type="revolute">
    <parent link="torso"/>
    <child link="thigh"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.61799" upper="0" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="thigh">
    <inertial>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <mass value="4.057890510886818"/>
      <inertia ixx="0.09329875682692193" ixy="0" ixz="0" iyy="0.09329875682692193" iyz="0" izz="0.004941463444708948"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.45" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="leg_joint" type="revolute">
    <parent link="thigh"/>
    <child link="leg"/>
    <origin xyz="0 0 -0.44999999999999996" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.61799" upper="0" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="leg">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2.7813566959781637"/>
      <inertia ixx="0.07230254017320971" ixy="0" ixz="0" iyy="0.07230254017320971" iyz="0" izz="0.0021821921450855186"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.5"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="foot_joint" type="revolute">
    <parent link="leg"/>
    <child link="foot"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="foot">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="3.1667253948185117"/>
      <inertia ixx="0.005374385384349131" ixy="0" ixz="0" iyy="0.02399774663482943" iyz="0" izz="0.02399774663482943"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 -1.5707963267948963 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="thigh_left_joint" type="revolute">
    <parent link="torso"/>
    <child link="thigh_left"/>
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.61799" upper="0" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="thigh_left">
    <inertial>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <mass value="4.057890510886818"/>
      <inertia ixx="0.09329875682692193" ixy="0" ixz="0" iyy="0.09329875682692193" iyz="0" izz="0.004941463444708948"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.45"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.45" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="color1"/>
    </visual>
  </link>

  <joint name="leg_left_joint" type="revolute">
    <parent link="thigh_left"/>
    <child link="leg_left"/>
    <origin xyz="0 0 -0.44999999999999996" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.61799" upper="0" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="leg_left">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2.7813566959781637"/>
      <inertia ixx="0.07230254017320971" ixy="0" ixz="0" iyy="0.07230254017320971" iyz="0" izz="0.0021821921450855186"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.5"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="color1"/>
    </visual>
  </link>

  <joint name="foot_left_joint" type="revolute">
    <parent link="leg_left"/>
    <child link="foot_left"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="100" velocity="1000"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>

  <link name="foot_left">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="3.1667253948185117"/>
      <inertia ixx="0.005374385384349131" ixy="0" ixz="0" iyy="0.02399774663482943" iyz="0" izz="0.02399774663482943"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 -1.5707963267948963 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="color1"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
      <material name="color1"/>
    </visual>
  </link>
</robot>
