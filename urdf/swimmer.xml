<!-- trpo_ros swimmer: a planar three-link swimmer (torso, mid, back capsules) in a
     viscous medium, moving in the x-y plane. The root is three named 1-DOF joints
     (slider1 along x, slider2 along y, free_body_rot about z) so that a
     sensor_msgs/JointState can carry the whole state. Every physical parameter equals
     the Swimmer-v4 benchmark model (Gymnasium); test/sim/model_test.cpp compares the
     compiled models and their trajectories. Lengths in m, angles in rad (the benchmark
     writes the joint range as +-100 degrees), link density 1000 kg/m^3; the medium has
     density 4000 kg/m^3 and viscosity 0.1 Pa s. No contacts (contype = conaffinity = 0). -->
<mujoco model="swimmer">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4" density="4000" viscosity="0.1"/>

  <default>
    <joint armature="0.1"/>
    <geom type="capsule" size="0.1" density="1000" condim="1" contype="0" conaffinity="0"
          rgba="0.8 0.6 0.4 1"/>
    <!-- Torque motors: ctrl in [-1, 1], torque = 150 N m * ctrl. -->
    <motor ctrllimited="true" ctrlrange="-1 1" gear="150"/>
  </default>

  <worldbody>
    <light pos="0 0 1.3" dir="0 0 -1.3" directional="true" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <geom name="floor" type="plane" pos="0 0 -0.1" size="40 40 0.1" condim="3" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 0">
      <joint name="slider1" type="slide" axis="1 0 0"/>
      <joint name="slider2" type="slide" axis="0 1 0"/>
      <joint name="free_body_rot" type="hinge" axis="0 0 1"/>
      <geom name="torso_geom" fromto="1.5 0 0 0.5 0 0"/>
      <camera name="track" mode="trackcom" pos="0 -3 3" xyaxes="1 0 0 0 1 1"/>
      <body name="mid" pos="0.5 0 0">
        <joint name="motor1_rot" type="hinge" axis="0 0 1" limited="true"
               range="-1.7453292519943295 1.7453292519943295"/>
        <geom name="mid_geom" fromto="0 0 0 -1 0 0"/>
        <body name="back" pos="-1 0 0">
          <joint name="motor2_rot" type="hinge" axis="0 0 1" limited="true"
                 range="-1.7453292519943295 1.7453292519943295"/>
          <geom name="back_geom" fromto="0 0 0 -1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="motor1" joint="motor1_rot"/>
    <motor name="motor2" joint="motor2_rot"/>
  </actuator>
</mujoco>
