<?xml version="1.0"?>
<!-- A one-joint arm whose base is a mesh (mesh_arm_link.stl beside this file: MuJoCo's
     URDF reader takes a mesh's file name and looks for it in the URDF's folder). For the
     read-only model folder test (test/sim/environment_test.cpp). -->
<robot name="mesh_arm">
  <link name="base">
    <collision><geometry><mesh filename="package://mesh_arm/mesh_arm_link.stl"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0.2 0 0"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="10"/>
  </joint>
</robot>
