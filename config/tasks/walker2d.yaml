# Gymnasium Walker2d-v4: observe qpos[1:] and clip(qvel, -10, 10); r = v_x + 1 - 1e-3 |u|^2;
# healthy while 0.8 < z < 2 m and -1 < pitch < 1 rad. Format: config/tasks.md.
name: walker2d
model: ../../urdf/walker2d.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor, thigh_left_motor, leg_left_motor, foot_left_motor]
observation:
  - type: joint_position
    joints: [rootz, rooty, thigh_joint, leg_joint, foot_joint, thigh_left_joint, leg_left_joint,
             foot_left_joint]
  - type: joint_velocity
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint, thigh_left_joint,
             leg_left_joint, foot_left_joint]
    clip: 10
reward:
  - {type: forward_velocity, joint: rootx, weight: 1.0}       # per m/s
  - {type: control_cost, weight: 1.0e-3}                      # per control^2
  - {type: alive_bonus, weight: 1.0}                          # per step
termination:
  healthy:
    - {type: joint_position, joints: [rootz], range: [0.8, 2.0], unit: m}
    - {type: joint_position, joints: [rooty], range: [-1.0, 1.0], unit: rad}
reset:
  position: {distribution: uniform, scale: 5.0e-3}
  velocity: {distribution: uniform, scale: 5.0e-3}
