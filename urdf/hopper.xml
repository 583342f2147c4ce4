<!-- trpo_ros hopper: a planar one-legged robot (torso, thigh, leg, foot) that moves in
     the x-z plane. The root is three named 1-DOF joints (rootx slide, rootz slide, rooty
     hinge) so that a sensor_msgs/JointState can carry the whole state. Every physical
     parameter equals the Hopper-v4 benchmark model (Gymnasium); test/sim/model_test.cpp
     compares the compiled models and their trajectories. Lengths in m, angles in rad,
     masses from capsule volumes at MuJoCo's default density 1000 kg/m^3.
     Joint conventions: qpos(rootz) is the torso height (ref 1.25), qpos(rooty) the torso
     pitch; thigh_joint, leg_joint, foot_joint turn about -y. -->
<mujoco model="hopper">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" condim="1" margin="0.001" solimp="0.8 0.8 0.01 0.5 2"
          friction="0.9 0.005 0.0001" rgba="0.8 0.6 0.4 1"/>
    <!-- Torque motors: ctrl in [-1, 1], torque = 200 N m * ctrl. -->
    <motor ctrllimited="true" ctrlrange="-1 1" gear="200"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 1.3" dir="0 0 -1" directional="true" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" size="20 20 0.125" condim="3" friction="1 0.005 0.0001"
          rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 1.25">
      <!-- Slides anchored at floor level (an anchor does not change a slide's motion). -->
      <joint name="rootx" class="root" type="slide" pos="0 0 -1.25" axis="1 0 0"/>
      <joint name="rootz" class="root" type="slide" pos="0 0 -1.25" axis="0 0 1" ref="1.25"/>
      <joint name="rooty" class="root" type="hinge" axis="0 1 0"/>
      <geom name="torso_geom" fromto="0 0 0.2 0 0 -0.2" size="0.05"/>
      <camera name="track" mode="trackcom" pos="0 -3 -0.25" xyaxes="1 0 0 0 0 1"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" axis="0 -1 0" range="-2.61799 0"/>
        <geom name="thigh_geom" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg" pos="0 0 -0.7">
          <joint name="leg_joint" pos="0 0 0.25" axis="0 -1 0" range="-2.61799 0"/>
          <geom name="leg_geom" fromto="0 0 0.25 0 0 -0.25" size="0.04"/>
          <body name="foot" pos="0.13 0 -0.35">
            <joint name="foot_joint" pos="-0.13 0 0.1" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="foot_geom" fromto="-0.26 0 0.1 0.13 0 0.1" size="0.06" friction="2 0.005 0.0001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="thigh_motor" joint="thigh_joint"/>
    <motor name="leg_motor" joint="leg_joint"/>
    <motor name="foot_motor" joint="foot_joint"/>
  </actuator>
</mujoco>
