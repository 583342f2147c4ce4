# Gymnasium Swimmer-v4: observe qpos[2:] and qvel; r = v_x - 1e-4 |u|^2; never terminates.
# Format: config/tasks.md.
name: swimmer
model: ../../urdf/swimmer.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [motor1, motor2]      # controls in [-1, 1], gear 150 N m
observation:
  - {type: joint_position, joints: [free_body_rot, motor1_rot, motor2_rot]}
  - {type: joint_velocity, joints: [slider1, slider2, free_body_rot, motor1_rot, motor2_rot]}
reward:
  - {type: forward_velocity, joint: slider1, weight: 1.0}     # per m/s
  - {type: control_cost, weight: 1.0e-4}                      # per control^2
reset:
  position: {distribution: uniform, scale: 0.1}
  velocity: {distribution: uniform, scale: 0.1}
