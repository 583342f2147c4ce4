<?xml version="1.0"?>
<!-- deploy.launch with the simulator and the controller as nodelets of one nodelet
     manager (/control_manager): /joint_states and /command pass between them as shared
     pointers, zero-copy, with no serialisation or TCP. Same topics, services, parameters
     and nodes names (/simulator, /controller) as deploy.launch:
       roslaunch trpo_ros deploy_nodelet.launch task:=hopper policy:=/abs/path/policy.trpo
       roslaunch trpo_ros deploy_nodelet.launch task_file:=/abs/path/robots/ant/ant.yaml policy:=...
     A robot driver written as a nodelet loads into the same manager the same way. -->
<launch>
  <arg name="task" default="hopper" doc="task the simulator runs"/>
  <arg name="task_file" default="" doc="task file (YAML, absolute path) instead of task: the simulator's and the policy's"/>
  <arg name="policy" doc="policy file to deploy (required; an absolute path)"/>
  <arg name="rviz" default="false" doc="start rviz with the robot model and TF"/>
  <arg name="realtime_factor" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="seed" default="0" doc="seed of the simulator's reset noise"/>
  <arg name="robot" default="$(eval task.split('_')[0])" doc="robot whose urdf/ROBOT.urdf is shown (a built-in task)"/>
  <arg name="urdf" default="$(eval '' if task_file else find('trpo_ros') + '/urdf/' + robot + '.urdf')" doc="URDF for robot_description and rviz's RobotModel (default: urdf/ROBOT.urdf for a built-in task, none for a task file); empty: none, rviz shows the MuJoCo model's geoms"/>
  <arg name="rviz_config" default="$(eval find('trpo_ros') + ('/config/' + robot if urdf else '/config/mujoco') + '.rviz')" doc="rviz configuration"/>

  <!-- Simulated time and lockstep, as deploy.launch. -->
  <param name="/use_sim_time" value="true"/>
  <param if="$(eval urdf != '')" name="robot_description" textfile="$(arg urdf)"/>
  <node pkg="nodelet" type="nodelet" name="control_manager" args="manager" output="screen" required="true"/>
  <node pkg="nodelet" type="nodelet" name="simulator" args="load trpo_ros/SimulatorNodelet control_manager"
        output="screen" required="true">
    <param name="task" value="$(arg task)"/>
    <param name="task_file" value="$(arg task_file)"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="wait_for_command" value="true"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="controller" args="load trpo_ros/PolicyNodelet control_manager"
        output="screen" required="true">
    <param name="policy" value="$(arg policy)"/>
    <param name="task_file" value="$(arg task_file)"/>
  </node>
  <node if="$(eval urdf != '')" pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
