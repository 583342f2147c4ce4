# TRPO paper, section 8.1: the walker with its full 18-D state (every qpos and qvel), the
# paper hopper's reward, plus a penalty on strong foot impacts (the paper gives no form;
# ours: 0.05 sum_feet max(0, F/(M g) - 1)^2, so standing or walking on one foot, F ~ M g,
# costs nothing while landing from a hop at several body weights does).
# Format: config/tasks.md.
name: walker2d_paper
model: ../../urdf/walker2d.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor, thigh_left_motor, leg_left_motor, foot_left_motor]
observation:
  - type: joint_position
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint, thigh_left_joint,
             leg_left_joint, foot_left_joint]
  - type: joint_velocity
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint, thigh_left_joint,
             leg_left_joint, foot_left_joint]
reward:
  - {type: forward_velocity, joint: rootx, weight: 1.0}       # per m/s
  - {type: control_cost, weight: 1.0e-5}                      # per control^2
  - {type: foot_impact, geoms: [foot_geom, foot_left_geom], weight: 0.05}
  - {type: alive_bonus, weight: 1.0, nonterminal: true}       # per non-terminal step
termination:
  healthy:
    - {type: joint_position, joints: [rootz], range: [0.8, 2.0], unit: m}
    - {type: joint_position, joints: [rooty], range: [-1.0, 1.0], unit: rad}
reset:
  position: {distribution: uniform, scale: 5.0e-3}
  velocity: {distribution: uniform, scale: 5.0e-3}
