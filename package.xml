<?xml version="1.0"?>
<package format="2">
  <name>trpo_ros</name>
  <version>0.1.0</version>
  <description>
    Trust Region Policy Optimization (Schulman et al. 2015) on MuJoCo simulations,
    as a ROS 1 package: simulator, rollout, learner and policy nodes.
  </description>
  <maintainer email="trpo-ros@example.org">trpo_ros developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>urdf</depend>
  <depend>urdfdom</depend>
  <depend>eigen</depend>
  <!-- Debian's libmujoco-dev 2.2.2; no rosdep key exists for it. -->
  <depend>mujoco</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
