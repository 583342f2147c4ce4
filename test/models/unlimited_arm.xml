<!-- A two-link arm whose motors have no control range (ctrllimited="false"), as many
     MJCF models ship: effort mode refuses it (the range is the policy's action bound),
     position mode trains it (unlimited_arm.yaml). -->
<mujoco model="unlimited_arm">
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
    <motor name="shoulder_motor" joint="shoulder" gear="2" ctrllimited="false"/>
    <motor name="elbow_motor" joint="elbow" gear="2" ctrllimited="false"/>
  </actuator>
</mujoco>
