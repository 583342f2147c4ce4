<launch>
  <!-- Trains a policy with TRPO through the ROS graph: rollout nodes
       /rollout_0 ... /rollout_N-1 send /trajectories to /learner, which publishes the
       new /policy (latched) after every iteration.
       roslaunch trpo_ros train.launch task:=cartpole iterations:=50 output:=/tmp/cartpole
       rosservice call /learner/update "iterations: 1"     (with auto:=false)
       Paper settings (Table 2): task:=hopper_paper mode:=vine
         config:=$(rospack find trpo_ros)/config/paper_hopper_vine.yaml -->
  <arg name="task" default="hopper" doc="task name (cartpole, cartpole_discrete, swimmer, hopper, walker2d, *_paper)"/>
  <arg name="task_file" default="" doc="a task file (YAML, config/tasks.md, absolute path) to train instead of task; the output folder is still named after task"/>
  <arg name="mode" default="single_path" doc="single_path or vine (paper section 5)"/>
  <arg name="workers" default="2" doc="rollout nodes /rollout_0 ... /rollout_N-1"/>
  <arg name="auto" default="true" doc="true: the learner trains `iterations` iterations by itself, then the launch ends; false: it waits for /learner/update calls"/>
  <arg name="iterations" default="0" doc="TRPO iterations; 0: the config's total_steps / steps per iteration"/>
  <arg name="seed" default="0" doc="seed of the policy and value initialisation and of the workers' noise streams"/>
  <arg name="output" default="$(optenv HOME /tmp)/trpo_ros/$(arg task)_$(arg mode)_s$(arg seed)" doc="folder of progress.csv, policy.trpo, checkpoint.bin and settings.yaml; a checkpoint in it made with the same settings is resumed"/>
  <arg name="resume" default="false" doc="true: also resume a checkpoint made with other settings (seed, task, mode, config)"/>
  <arg name="config" default="$(find trpo_ros)/config/$(arg task).yaml" doc="task and algorithm parameters (YAML), documented knob by knob"/>
  <arg name="overlap_value_fit" default="true" doc="true: the learner publishes each new policy before its value fit, which runs while the workers sample (same results, bit for bit)"/>
  <arg name="rviz" default="false" doc="true: also a simulator, a controller following /policy, robot_state_publisher and rviz, to watch the latest policy while it trains"/>

  <!-- The learner ends the launch when auto training is done (or fails to start). -->
  <node pkg="trpo_ros" type="learner_node" name="learner" required="true" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="task" value="$(arg task)"/>
    <param name="task_file" value="$(arg task_file)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="auto" value="$(arg auto)"/>
    <param if="$(eval int(arg('iterations')) > 0)" name="iterations" value="$(arg iterations)"/>
    <param name="output" value="$(arg output)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="workers" value="$(arg workers)"/>
    <param name="overlap_value_fit" value="$(arg overlap_value_fit)"/>
  </node>

  <include file="$(dirname)/rollout_workers.launch">
    <arg name="count" value="$(arg workers)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="task" value="$(arg task)"/>
    <arg name="task_file" value="$(arg task_file)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <group if="$(arg rviz)">
    <include file="$(dirname)/sim.launch">
      <arg name="task" value="$(arg task)"/>
      <arg name="task_file" value="$(arg task_file)"/>
      <arg name="rviz" value="true"/>
    </include>
    <!-- No ~policy file: the controller runs each policy the learner publishes. -->
    <node pkg="trpo_ros" type="policy_node" name="controller" output="screen">
      <param name="task_file" value="$(arg task_file)"/>
    </node>
  </group>
</launch>
