<!-- A two-link arm in a vertical plane, for the position-target deploy test
     (test/ros/position_targets.test): hinge joints with the model's own motors. -->
<mujoco model="pd_arm">
  <option timestep="0.01"/>
  <worldbody>
    <body name="upper" pos="0 0 1">
      <joint name="shoulder" type="hinge" axis="0 1 0" damping="0.05"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.04" mass="1"/>
      <body name="lower" pos="0.5 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0" damping="0.05"/>
        <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="0.5"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="2" ctrllimited="true" ctrlrange="-100 100"/>
    <motor name="elbow_motor" joint="elbow" gear="2" ctrllimited="true" ctrlrange="-100 100"/>
  </actuator>
</mujoco>
