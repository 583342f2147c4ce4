<?xml version="1.0"?>
<!-- trpo_ros swimmer: planar three-link swimmer in the x-y plane. The planar root is
     slider1 (prismatic, x) -> slider2 (prismatic, y) -> free_body_rot (continuous,
     yaw) between massless links rooted at world.
     Written for trpo_ros from urdf/swimmer.xml (same bodies, joints, inertias): the
     MuJoCo model is what is simulated; this file gives robot_state_publisher, rviz and
     urdfdom the kinematic tree. test/sim/urdf_test.cpp holds the two to the same joints
     (names, types, axes, limits, damping), frames, masses and inertias.
     Conventions: each link frame sits at its joint (MuJoCo body frame moved to the
     joint anchor); joint values equal MuJoCo qpos; capsules are drawn as a cylinder
     and two spheres. URDF requires limits on prismatic joints: +-1000 m stands for an
     unlimited MuJoCo slide, velocity 1000 for "no velocity limit"; effort is the
     actuator force or torque at full control (gear x |ctrl| max), 0 where unactuated. -->
<robot name="swimmer">
  <material name="color0">
    <color rgba="0.8 0.6 0.4 1"/>
  </material>

  <link name="world"/>

  <link name="slider1_link"/>

  <joint name="slider1" type="prismatic">
    <parent link="world"/>
    <child link="slider1_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="slider2_link"/>

  <joint name="slider2" type="prismatic">
    <parent link="slider1_link"/>
    <child link="slider2_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <joint name="free_body_rot" type="continuous">
    <parent link="slider2_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="torso">
    <inertial>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <mass value="35.604716740684324"/>
      <inertia ixx="0.17383479349863523" ixy="0" ixz="0" iyy="3.9175660390264717" iyz="0" izz="3.9175660390264717"/>
    </inertial>
    <visual>
      <origin xyz="1 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.1" length="1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="1.5 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="motor1_rot" type="revolute">
    <parent link="torso"/>
    <child link="mid"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="150" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="mid">
    <inertial>
      <origin xyz="-0.5 0 0" rpy="0 0 0"/>
      <mass value="35.604716740684324"/>
      <inertia ixx="0.17383479349863523" ixy="0" ixz="0" iyy="3.9175660390264717" iyz="0" izz="3.9175660390264717"/>
    </inertial>
    <visual>
      <origin xyz="-0.5 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.1" length="1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="-1 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
  </link>

  <joint name="motor2_rot" type="revolute">
    <parent link="mid"/>
    <child link="back"/>
    <origin xyz="-1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="150" velocity="1000"/>
    <dynamics damping="0" friction="0"/>
  </joint>

  <link name="back">
    <inertial>
      <origin xyz="-0.5 0 0" rpy="0 0 0"/>
      <mass value="35.604716740684324"/>
      <inertia ixx="0.17383479349863523" ixy="0" ixz="0" iyy="3.9175660390264717" iyz="0" izz="3.9175660390264717"/>
    </inertial>
    <visual>
      <origin xyz="-0.5 0 0" rpy="0 1.5707963267948963 0"/>
      <geometry><cylinder radius="0.1" length="1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="-1 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="color0"/>
    </visual>
  </link>
</robot>
