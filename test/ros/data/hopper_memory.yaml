# The hopper with the last action and a history in its observation (no noise: the test
# compares the controller's observation with the simulator's), for memory_deploy.test.
name: hopper_memory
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
