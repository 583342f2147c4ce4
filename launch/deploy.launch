<?xml version="1.0"?>
<!-- Runs a trained policy as the controller of the task's simulator:
       roslaunch trpo_ros deploy.launch task:=hopper policy:=runs/.../policy.trpo rviz:=true
     /controller (policy_node) reads /joint_states and commands /command, the effort
     contract of ros_control's JointGroupEffortController; remap both to drive a robot. -->
<launch>
  <arg name="task" default="hopper" doc="task the simulator runs"/>
  <arg name="task_file" default="" doc="task file (YAML, absolute path) instead of task: the simulator's and the policy's"/>
  <arg name="policy" doc="policy file to deploy (required)"/>
  <arg name="rviz" default="false" doc="start rviz with the robot model and TF"/>
  <arg name="realtime_factor" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="seed" default="0" doc="seed of the simulator's reset noise"/>

  <include file="$(find trpo_ros)/launch/sim.launch">
    <arg name="task" value="$(arg task)"/>
    <arg name="task_file" value="$(arg task_file)"/>
    <arg name="realtime_factor" value="$(arg realtime_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <!-- Simulated time and lockstep: the controller answers every step at any realtime_factor. -->
    <arg name="use_sim_time" value="true"/>
    <arg name="wait_for_command" value="true"/>
  </include>

  <node pkg="trpo_ros" type="policy_node" name="controller" output="screen" required="true">
    <param name="policy" value="$(arg policy)"/>
    <param name="task_file" value="$(arg task_file)"/>
  </node>
</launch>
