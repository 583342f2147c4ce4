# Test task: the hopper with every sim-to-real knob at once (environment_test restores it
# bit for bit): a randomised model, sensor noise, action delay, pushes, last action and
# history. Format: config/tasks.md.
name: hopper_sim_to_real
model: ../../../urdf/hopper.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor]   # controls in [-1, 1], gear 200 N m
observation:
  - {type: joint_position, joints: [rootz, rooty, thigh_joint, leg_joint, foot_joint]}
  - type: joint_velocity
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]
    clip: 10
    history: 3
  - {type: last_action, history: 2}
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
  - {type: body_mass, bodies: all, range: [0.8, 1.2], per_element: true}
  - {type: body_added_mass, bodies: [torso], range: [-1, 3]}
  - {type: body_com_offset, bodies: [torso], range: [-0.02, 0.02]}
  - {type: geom_friction, geoms: all, range: [0.5, 1.25]}
  - {type: joint_damping, joints: all, range: [0.5, 1.5]}
  - {type: joint_armature, joints: all, range: [0.8, 1.2], distribution: log_uniform}
  - {type: actuator_strength, actuators: all, range: [0.9, 1.1], per_element: true}
observation_noise:
  - {type: joint_position, scale: 0.01}
  - {type: joint_velocity, scale: 0.15, distribution: normal}
action_delay: [0.0, 0.02]
observation_delay: [0.0, 0.024]
perturbation:
  - {type: velocity, body: torso, axes: [x, z], range: [-0.5, 0.5], interval: [0.2, 0.5]}
  - {type: force, body: thigh, axes: [x], range: [-30, 30], interval: [0.1, 0.3], duration: 0.01}
