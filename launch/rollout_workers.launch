<launch>
  <!-- Rollout nodes /rollout_<index> ... /rollout_<count-1>, one per process, each with
       its own MuJoCo instance. roslaunch has no loop, so this file includes itself with
       index + 1 until index reaches count. Used by train.launch.

       More workers on another machine, for a learner started elsewhere: on that machine,
       with the learner's master and the machine's own address,
         ROS_MASTER_URI=http://LEARNER_HOST:11311 ROS_IP=THIS_HOST_ADDRESS            roslaunch trpo_ros rollout_workers.launch task:=hopper index:=2 count:=6
       starts /rollout_2 ... /rollout_5 (worker ids 2..5: noise streams of their own).
       They join at the learner's next request. From the learner's launch file instead:
         <machine name="box2" address="box2" env-loader="/path/to/ws/env.sh"/>
         <include file="$(find trpo_ros)/launch/rollout_workers.launch">
           <arg name="task" value="hopper"/> <arg name="index" value="2"/>
           <arg name="count" value="6"/> <arg name="machine" value="box2"/>
         </include>
       (ROS_IP of every host must be an address the others reach.) -->
  <arg name="count" doc="one past the last worker index: workers index ... count-1 start here (required)"/>
  <arg name="index" default="0" doc="worker index of the first node here: /rollout_INDEX, its noise stream"/>
  <arg name="task" default="hopper" doc="task name (as the learner's)"/>
  <arg name="task_file" default="" doc="a task file (YAML, absolute path) instead of the built-in task (as the learner's)"/>
  <arg name="config" default="$(find trpo_ros)/config/$(arg task).yaml" doc="task and algorithm parameters (YAML); gamma discounts ~rollout_from_state's branch returns"/>
  <arg name="seed" default="0" doc="base seed of every worker's noise stream"/>
  <arg name="machine" default="" doc="a &lt;machine&gt; declared by the including file, to run the workers on another host"/>

  <group if="$(eval int(arg('index')) &lt; int(arg('count')))">
    <node pkg="trpo_ros" type="rollout_node" name="rollout_$(arg index)" machine="$(arg machine)"
          output="screen">
      <!-- The config's gamma discounts ~rollout_from_state's branch returns; the rest of
           the sampling recipe comes with each request of the learner. -->
      <rosparam command="load" file="$(arg config)"/>
      <param name="task" value="$(arg task)"/>
      <param name="task_file" value="$(arg task_file)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="worker_id" value="$(arg index)"/>
    </node>
    <include file="$(dirname)/rollout_workers.launch">
      <arg name="count" value="$(arg count)"/>
      <arg name="index" value="$(eval int(arg('index')) + 1)"/>
      <arg name="config" value="$(arg config)"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="task_file" value="$(arg task_file)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="machine" value="$(arg machine)"/>
    </include>
  </group>
</launch>
