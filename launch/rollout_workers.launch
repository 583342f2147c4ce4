<launch>
  <!-- Rollout nodes /rollout_<index> ... /rollout_<count-1>, one per process, each with
       its own MuJoCo instance. roslaunch has no loop, so this file includes itself with
       index + 1 until index reaches count. Used by train.launch. -->
  <arg name="count"/>
  <arg name="index" default="0"/>
  <arg name="config"/>
  <arg name="task"/>
  <arg name="seed"/>
  <!-- A <machine> declared by the including file, to run the workers on another host. -->
  <arg name="machine" default=""/>

  <group if="$(eval int(arg('index')) &lt; int(arg('count')))">
    <node pkg="trpo_ros" type="rollout_node" name="rollout_$(arg index)" machine="$(arg machine)"
          output="screen">
      <!-- The config's gamma discounts ~rollout_from_state's branch returns; the rest of
           the sampling recipe comes with each request of the learner. -->
      <rosparam command="load" file="$(arg config)"/>
      <param name="task" value="$(arg task)"/>
      <param name="model_directory" value="$(find trpo_ros)/urdf"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="worker_id" value="$(arg index)"/>
    </node>
    <include file="$(dirname)/rollout_workers.launch">
      <arg name="count" value="$(arg count)"/>
      <arg name="index" value="$(eval int(arg('index')) + 1)"/>
      <arg name="config" value="$(arg config)"/>
      <arg name="task" value="$(arg task)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="machine" value="$(arg machine)"/>
    </include>
  </group>
</launch>
