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
  <!-- The simulator as a stand-in for a robot that is not the model (sim.launch). -->
  <arg name="robot_task_file" default="" doc="the simulator's own task file (absolute path), simulated as it says (e.g. the policy's task with fixed randomization draws); default: the policy's task on its nominal model (its randomization, noise, delay and pushes off)"/>
  <arg name="mass_scale" default="1.0" doc="stand-in: every body's mass and inertia x this"/>
  <arg name="friction_scale" default="1.0" doc="stand-in: every geom's sliding friction x this"/>
  <arg name="motor_strength" default="1.0" doc="stand-in: every actuator's gear x this"/>
  <arg name="command_delay" default="0.0" doc="stand-in: s before a command takes effect"/>
  <arg name="push" default="0.0" doc="stand-in: m/s kicks of the root body every 2 s"/>
  <arg name="joint_state_delay" default="0.0" doc="stand-in: s between measuring and publishing joint states"/>
  <arg name="joint_position_noise" default="0.0" doc="stand-in: U(-a, a) noise on each published joint position (rad or m)"/>
  <arg name="joint_velocity_noise" default="0.0" doc="stand-in: U(-a, a) noise on each published joint velocity (rad/s or m/s)"/>

  <include file="$(find trpo_ros)/launch/sim.launch">
    <arg name="task" value="$(arg task)"/>
    <arg name="task_file" value="$(eval robot_task_file or task_file)"/>
    <arg name="nominal" value="$(eval robot_task_file == '')"/>
    <arg name="realtime_factor" value="$(arg realtime_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <!-- Simulated time and lockstep: the controller answers every step at any realtime_factor. -->
    <arg name="use_sim_time" value="true"/>
    <arg name="wait_for_command" value="true"/>
    <arg name="mass_scale" value="$(arg mass_scale)"/>
    <arg name="friction_scale" value="$(arg friction_scale)"/>
    <arg name="motor_strength" value="$(arg motor_strength)"/>
    <arg name="command_delay" value="$(arg command_delay)"/>
    <arg name="push" value="$(arg push)"/>
    <arg name="joint_state_delay" value="$(arg joint_state_delay)"/>
    <arg name="joint_position_noise" value="$(arg joint_position_noise)"/>
    <arg name="joint_velocity_noise" value="$(arg joint_velocity_noise)"/>
  </include>

  <node pkg="trpo_ros" type="policy_node" name="controller" output="screen" required="true">
    <param name="policy" value="$(arg policy)"/>
    <param name="task_file" value="$(arg task_file)"/>
  </node>
</launch>
