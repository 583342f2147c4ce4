# TRPO paper, section 8.1: the swimmer with its full 10-D state (every qpos and qvel) and
# r = v_x - 1e-5 |u|^2; never terminates. Format: config/tasks.md.
name: swimmer_paper
model: ../../urdf/swimmer.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [motor1, motor2]      # controls in [-1, 1], gear 150 N m
observation:
  - {type: joint_position, joints: [slider1, slider2, free_body_rot, motor1_rot, motor2_rot]}
  - {type: joint_velocity, joints: [slider1, slider2, free_body_rot, motor1_rot, motor2_rot]}
reward:
  - {type: forward_velocity, joint: slider1, weight: 1.0}     # per m/s
  - {type: control_cost, weight: 1.0e-5}                      # per control^2
reset:
  position: {distribution: uniform, scale: 0.1}
  velocity: {distribution: uniform, scale: 0.1}
