<?xml version="1.0"?>
<!-- A task's simulation for people to watch or drive: simulator_node as /simulator,
     robot_state_publisher turning its /joint_states into TF from the robot's URDF, and
     optionally rviz. Included by deploy.launch and by train.launch (rviz:=true).
     urdf:="" (a model without a URDF twin): no robot_state_publisher; rviz shows the
     MuJoCo geoms the simulator publishes on /simulator/visual (config/mujoco.rviz). -->
<launch>
  <arg name="task" default="hopper" doc="task name (config/tasks/TASK.yaml: cartpole, cartpole_discrete, swimmer, hopper, walker2d, *_paper)"/>
  <arg name="task_file" default="" doc="task file (YAML, absolute path) to simulate instead of task"/>
  <!-- The robot is the task name up to its first underscore (hopper_paper -> hopper). -->
  <arg name="robot" default="$(eval task.split('_')[0])" doc="robot whose urdf/ROBOT.urdf is shown"/>
  <arg name="realtime_factor" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="auto_reset" default="true" doc="reset when an episode terminates or is truncated"/>
  <arg name="seed" default="0" doc="seed of the reset noise"/>
  <arg name="use_sim_time" default="false" doc="publish /clock; every node of the graph then follows simulated time"/>
  <arg name="wait_for_command" default="false" doc="lockstep: each step waits for the controller's command"/>
  <arg name="rviz" default="false" doc="start rviz"/>
  <arg name="nominal" default="false" doc="simulate the model as loaded: the task's randomization, observation_noise, action_delay and perturbation off"/>
  <!-- A stand-in for a robot that is not the model (README Node API, simulator_node). -->
  <arg name="mass_scale" default="1.0" doc="stand-in: every body's mass and inertia x this"/>
  <arg name="friction_scale" default="1.0" doc="stand-in: every geom's sliding friction x this"/>
  <arg name="motor_strength" default="1.0" doc="stand-in: every actuator's gear x this (the controller keeps the nominal)"/>
  <arg name="command_delay" default="0.0" doc="stand-in: s before a command takes effect"/>
  <arg name="push" default="0.0" doc="stand-in: m/s kicks of the root body every 2 s"/>
  <arg name="joint_state_delay" default="0.0" doc="stand-in: s between measuring and publishing joint states (and odom, imu)"/>
  <arg name="joint_position_noise" default="0.0" doc="stand-in: U(-a, a) noise on each published joint position (rad or m)"/>
  <arg name="joint_velocity_noise" default="0.0" doc="stand-in: U(-a, a) noise on each published joint velocity (rad/s or m/s)"/>
  <arg name="urdf" default="$(eval '' if task_file else find('trpo_ros') + '/urdf/' + robot + '.urdf')" doc="URDF for robot_description and rviz's RobotModel (default: urdf/ROBOT.urdf for a built-in task, none for a task file); empty: none, rviz shows the MuJoCo model's geoms"/>
  <arg name="rviz_config" default="$(eval find('trpo_ros') + ('/config/' + robot if urdf else '/config/mujoco') + '.rviz')" doc="rviz configuration (fixed frame world): config/ROBOT.rviz with a URDF, config/mujoco.rviz without"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <param if="$(eval urdf != '')" name="robot_description" textfile="$(arg urdf)"/>

  <node pkg="trpo_ros" type="simulator_node" name="simulator" output="screen" required="true">
    <param name="task" value="$(arg task)"/>
    <param name="task_file" value="$(arg task_file)"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <param name="auto_reset" value="$(arg auto_reset)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="wait_for_command" value="$(arg wait_for_command)"/>
    <param name="nominal" value="$(arg nominal)"/>
    <param name="mass_scale" value="$(arg mass_scale)"/>
    <param name="friction_scale" value="$(arg friction_scale)"/>
    <param name="motor_strength" value="$(arg motor_strength)"/>
    <param name="command_delay" value="$(arg command_delay)"/>
    <param name="push" value="$(arg push)"/>
    <param name="joint_state_delay" value="$(arg joint_state_delay)"/>
    <param name="joint_position_noise" value="$(arg joint_position_noise)"/>
    <param name="joint_velocity_noise" value="$(arg joint_velocity_noise)"/>
  </node>

  <node if="$(eval urdf != '')" pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
