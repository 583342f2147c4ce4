<!-- trpo_ros walker2d: a planar biped (torso and two legs of thigh, leg, foot) that moves
     in the x-z plane. The root is three named 1-DOF joints (rootx slide, rootz slide,
     rooty hinge) so that a sensor_msgs/JointState can carry the whole state. Every
     physical parameter equals the Walker2d-v4 benchmark model (Gymnasium);
     test/sim/model_test.cpp compares the compiled models and their trajectories.
     Lengths in m, angles in rad, masses from capsule volumes at density 1000 kg/m^3.
     Only robot-floor contacts exist (robot geoms have conaffinity 0, the floor 1).
     The right leg is thigh/leg/foot, the left one thigh_left/leg_left/foot_left; the
     left foot has the higher friction (1.9), as in the benchmark. -->
<mujoco model="walker2d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="RK4"/>

  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom type="capsule" conaffinity="0" friction="0.9 0.1 0.1" rgba="0.8 0.6 0.4 1"/>
    <!-- Torque motors: ctrl in [-1, 1], torque = 100 N m * ctrl. -->
    <motor ctrllimited="true" ctrlrange="-1 1" gear="100"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0"/>
    </default>
    <default class="left">
      <geom rgba="0.7 0.3 0.6 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 1.3" dir="0 0 -1" directional="true" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" friction="0.7 0.1 0.1"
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
          <body name="foot" pos="0.2 0 -0.35">
            <joint name="foot_joint" pos="-0.2 0 0.1" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="foot_geom" fromto="-0.2 0 0.1 0 0 0.1" size="0.06"/>
          </body>
        </body>
      </body>
      <body name="thigh_left" pos="0 0 -0.2" childclass="left">
        <joint name="thigh_left_joint" axis="0 -1 0" range="-2.61799 0"/>
        <geom name="thigh_left_geom" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg_left" pos="0 0 -0.7">
          <joint name="leg_left_joint" pos="0 0 0.25" axis="0 -1 0" range="-2.61799 0"/>
          <geom name="leg_left_geom" fromto="0 0 0.25 0 0 -0.25" size="0.04"/>
          <body name="foot_left" pos="0.2 0 -0.35">
            <joint name="foot_left_joint" pos="-0.2 0 0.1" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="foot_left_geom" fromto="-0.2 0 0.1 0 0 0.1" size="0.06" friction="1.9 0.1 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="thigh_motor" joint="thigh_joint"/>
    <motor name="leg_motor" joint="leg_joint"/>
    <motor name="foot_motor" joint="foot_joint"/>
    <motor name="thigh_left_motor" joint="thigh_left_joint"/>
    <motor name="leg_left_motor" joint="leg_left_joint"/>
    <motor name="foot_left_motor" joint="foot_left_joint"/>
  </actuator>
</mujoco>
