<library path="lib/libtrpo_ros_nodelets">
  <class name="trpo_ros/PolicyNodelet" type="trpo_ros::PolicyNodelet" base_class_type="nodelet::Nodelet">
    <description>policy_node as a nodelet: a trained policy as a controller (JointState in, Float64MultiArray efforts out), zero-copy with a driver in the same manager.</description>
  </class>
  <class name="trpo_ros/SimulatorNodelet" type="trpo_ros::SimulatorNodelet" base_class_type="nodelet::Nodelet">
    <description>simulator_node as a nodelet: a task's MuJoCo simulation with the effort-command contract, zero-copy with a controller in the same manager.</description>
  </class>
</library>
