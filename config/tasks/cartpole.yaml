# Cart-pole balance (Barto, Sutton and Anderson 1983): fail when |x| > 2.4 m or the pole
# leans more than 12 degrees; +1 per step; 0.02 s steps (Euler at 0.01 s, frame skip 2).
# Format: config/tasks.md.
name: cartpole
model: ../../urdf/cartpole.xml
frame_skip: 2
episode_limit: 500
action:
  actuators: [cart_force]          # control in [-1, 1], gear 10 N
observation:
  - {type: joint_position, joints: [cart_joint, pole_joint]}
  - {type: joint_velocity, joints: [cart_joint, pole_joint]}
reward:
  - {type: alive_bonus, weight: 1.0}
termination:
  healthy:
    - {type: joint_position, joints: [cart_joint], range: [-2.4, 2.4], unit: m}
    - {type: joint_position, joints: [pole_joint], range: [-12, 12], unit: deg}
reset:
  position: {distribution: uniform, scale: 0.05}
  velocity: {distribution: uniform, scale: 0.05}
