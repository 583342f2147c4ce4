<?xml version="1.0"?>
<package format="3">
  <name>trpo_ros</name>
  <version>0.1.0</version>
  <description>
    Trust Region Policy Optimization (Schulman et al. 2015) on MuJoCo simulations,
    as a ROS 1 package: simulator, rollout, learner and policy nodes.
  </description>
  <maintainer email="trpo-ros@example.org">trpo_ros developers</maintainer>
  <license>MIT</license>

  <!-- Keys: ROS packages by name, system libraries and tools by their rosdep keys
       (rosdep/base.yaml and python.yaml of ros/rosdistro, each with a Debian entry).
       On Debian 12 the ROS packages are Debian's own (ros-*, lib*-dev, python3-*;
       ./trpo setup installs them): rosdep's noetic index maps ROS package keys to
       ros-noetic-* packages, which Debian 12 does not have.
       MuJoCo 2.2 (Debian's libmujoco-dev) has no rosdep key, so it is not listed;
       ./trpo setup installs it, with libqhull-dev and the OpenGL headers that its CMake
       configuration asks for. -->
  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rosgraph_msgs</depend>
  <!-- simulator_node: body poses on TF and geom markers (rviz without a URDF). -->
  <depend>tf2_ros</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <!-- A floating base's state: simulator_node publishes it, policy_node reads it. -->
  <depend>nav_msgs</depend>
  <!-- trpo_core's public headers include Eigen. -->
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <!-- Task files (config/tasks/*.yaml): Debian's libyaml-cpp-dev. -->
  <build_depend>yaml-cpp</build_depend>
  <exec_depend>yaml-cpp</exec_depend>
  <!-- The CRC-32 of policy files and checkpoints: Debian's zlib1g-dev. -->
  <depend>zlib</depend>
  <!-- The C++ tools' and benchmarks' command lines: Debian's libboost-program-options-dev. -->
  <depend>boost</depend>
  <!-- Asked for by MuJoCo's CMake configuration. -->
  <build_depend>libqhull</build_depend>
  <build_depend>opengl</build_depend>
  <!-- The learner's Train action, /diagnostics, the policy and simulator nodelets. -->
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- Launch files and ./trpo train / deploy (scripts/). -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-psutil</exec_depend>
  <!-- An installed train.py finds config/ through rospkg. -->
  <exec_depend>python3-rospkg</exec_depend>
  <!-- The shell tools on every topic and service (README "Node API"): rostopic echo/hz/pub,
       rosservice call, rosmsg show, rosbag record/play, with the Python message
       packages they decode /tf (tf2_msgs, geometry_msgs) and /clock with. -->
  <exec_depend>rostopic</exec_depend>
  <exec_depend>rosservice</exec_depend>
  <exec_depend>rosmsg</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <!-- test/sim/urdf_test: URDF and MuJoCo twin agree. -->
  <test_depend>liburdfdom-dev</test_depend>
  <!-- test/ros/rviz.test: rviz under Xvfb, screenshot with import. -->
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>
  <!-- test/ros/multihost.test: network namespaces. -->
  <test_depend>iproute2</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
