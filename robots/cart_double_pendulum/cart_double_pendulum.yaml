# A double inverted pendulum on a cart, described by a URDF only (no MJCF twin: MuJoCo
# loads the URDF, and the task declares the cart's motor, which a URDF cannot hold).
# Balance both poles upright: +1 per step while the poles stay within the healthy
# angles and the cart on its rail, less a small control cost.
# Format: config/tasks.md. Train: ./trpo train --task-file robots/cart_double_pendulum/cart_double_pendulum.yaml
name: cart_double_pendulum
model: cart_double_pendulum.urdf
frame_skip: 2                        # dt = 2 x 0.01 s
episode_limit: 1000                  # 20 s
action:
  actuators:
    - {name: cart_motor, joint: slider, gear: 50, control_range: [-1, 1]}   # N per control
observation:
  - {type: joint_position, joints: [slider, hinge1, hinge2]}
  - {type: joint_velocity, joints: [slider, hinge1, hinge2], clip: 20}
reward:
  - {type: alive_bonus, weight: 1.0}                                # per step
  - {type: control_cost, weight: 1.0e-3}                            # per control^2
termination:
  healthy:
    - {type: joint_position, joints: [slider], range: [-0.95, 0.95], unit: m}
    - {type: joint_position, joints: [hinge1], range: [-25, 25], unit: deg}
    - {type: joint_position, joints: [hinge2], range: [-40, 40], unit: deg}
reset:
  position: {distribution: uniform, scale: 0.05}
  velocity: {distribution: uniform, scale: 0.05}
