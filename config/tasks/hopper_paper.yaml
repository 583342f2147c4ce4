# TRPO paper, section 8.1: the hopper with its full 12-D state (every qpos and qvel),
# r = v_x - 1e-5 |u|^2 + 1 per non-terminal step, ended on torso height and angle (the
# paper gives no thresholds; these are Gymnasium's). Format: config/tasks.md.
name: hopper_paper
model: ../../urdf/hopper.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor]   # controls in [-1, 1], gear 200 N m
observation:
  - {type: joint_position, joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]}
  - {type: joint_velocity, joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]}
reward:
  - {type: forward_velocity, joint: rootx, weight: 1.0}       # per m/s
  - {type: control_cost, weight: 1.0e-5}                      # per control^2
  - {type: alive_bonus, weight: 1.0, nonterminal: true}       # per non-terminal step
termination:
  healthy:
    - {type: joint_position, joints: [rootz], range: [0.7, .inf], unit: m}
    - {type: joint_position, joints: [rooty], range: [-0.2, 0.2], unit: rad}
reset:
  position: {distribution: uniform, scale: 5.0e-3}
  velocity: {distribution: uniform, scale: 5.0e-3}
