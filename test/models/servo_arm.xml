<!-- The arm with MuJoCo position servos (<position kp>): their control is a joint target,
     not an effort; a task on it is refused with what to write instead. -->
<mujoco model="servo_arm">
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
    <position name="shoulder_servo" joint="shoulder" kp="50" ctrllimited="true" ctrlrange="-1.5 1.5"/>
    <position name="elbow_servo" joint="elbow" kp="30" ctrllimited="true" ctrlrange="-2 2"/>
  </actuator>
</mujoco>
