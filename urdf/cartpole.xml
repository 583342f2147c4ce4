<!-- trpo_ros cart-pole: Barto, Sutton and Anderson (1983). A cart of 1.0 kg on a
     frictionless rail along x carries a uniform pole of 0.1 kg and length 1.0 m (half
     length l = 0.5 m, inertia about its centre m (2l)^2 / 12), hinged about y at the
     cart; the motor pushes the cart with up to 10 N. Gravity 9.8 m/s^2 as in the paper.
     pole_joint = 0 is upright; a positive angle tilts the pole towards +x.
     Euler integration at 0.01 s; the task's frame skip 2 gives Barto's 0.02 s step.
     The rail's end stops (+-3 m) lie beyond the task's failure bound |x| > 2.4 m.
     No contacts: all geoms are visual (contype = conaffinity = 0); inertias are explicit. -->
<mujoco model="cartpole">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.01" integrator="Euler" gravity="0 0 -9.8"/>

  <default>
    <joint armature="0" damping="0"/>
    <geom contype="0" conaffinity="0"/>
    <!-- Force motor: ctrl in [-1, 1], force = 10 N * ctrl. -->
    <motor ctrllimited="true" ctrlrange="-1 1" gear="10"/>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 -0.1" size="4 2 0.1" rgba="0.8 0.9 0.8 1"/>
    <geom name="rail" type="capsule" fromto="-3 0 0 3 0 0" size="0.02" rgba="0.3 0.3 0.3 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="cart_joint" type="slide" axis="1 0 0" range="-3 3"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.01 0.01 0.01"/>
      <geom name="cart_geom" type="box" size="0.2 0.1 0.05" rgba="0.2 0.4 0.8 1"/>
      <body name="pole" pos="0 0 0">
        <joint name="pole_joint" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0.5" mass="0.1" diaginertia="0.008333333333333333 0.008333333333333333 1e-6"/>
        <geom name="pole_geom" type="capsule" fromto="0 0 1 0 0 0" size="0.02" rgba="0.8 0.6 0.4 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="cart_force" joint="cart_joint"/>
  </actuator>
</mujoco>
