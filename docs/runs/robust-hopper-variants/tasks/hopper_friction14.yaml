# Variant of config/tasks/hopper.yaml (docs/runs/robust-hopper-variants): every geom's
# friction fixed at x1.4 (is that world learnable by itself?)
# Gymnasium Hopper-v4: observe qpos[1:] and clip(qvel, -10, 10); r = v_x + 1 - 1e-3 |u|^2
# (the +1 also on the terminating step); healthy while z > 0.7 m, |pitch| < 0.2 rad and
# every entry of concat(qpos, qvel)[2:] lies in (-100, 100). Format: config/tasks.md.
name: hopper_friction14
model: ../../../../urdf/hopper.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor]   # controls in [-1, 1], gear 200 N m
observation:
  - {type: joint_position, joints: [rootz, rooty, thigh_joint, leg_joint, foot_joint]}
  - type: joint_velocity
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]
    clip: 10
reward:
  - {type: forward_velocity, joint: rootx, weight: 1.0}       # per m/s
  - {type: control_cost, weight: 1.0e-3}                      # per control^2
  - {type: alive_bonus, weight: 1.0}                          # per step
termination:
  healthy:
    - {type: joint_position, joints: [rootz], range: [0.7, .inf], unit: m}
    - {type: joint_position, joints: [rooty], range: [-0.2, 0.2], unit: rad}
    - {type: joint_position, joints: [rooty, thigh_joint, leg_joint, foot_joint], range: [-100, 100]}
    - type: joint_velocity
      joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]
      range: [-100, 100]
reset:
  position: {distribution: uniform, scale: 5.0e-3}
  velocity: {distribution: uniform, scale: 5.0e-3}
randomization:
  - {type: geom_friction, geoms: all, range: [1.4, 1.4]}
