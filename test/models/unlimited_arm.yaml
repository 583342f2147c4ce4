# The unlimited-actuator arm in position mode: the action (PD targets around a pose) is
# bounded by [-1, 1] whatever the actuators' range; the PD torques are not clamped. One
# MuJoCo step per environment step (position_targets_unlimited.test checks each torque).
name: unlimited_arm
model: unlimited_arm.xml
frame_skip: 1
episode_limit: 200
action:
  mode: position
  actuators:
    - {name: shoulder_motor, stiffness: 50.0, damping: 1.0, default: 0.3, scale: 0.5}
    - {name: elbow_motor, stiffness: 30.0, damping: 0.5, default: -0.4, scale: 0.8}
observation:
  - {type: joint_position, joints: [shoulder, elbow]}
  - {type: joint_velocity, joints: [shoulder, elbow]}
reward:
  - {type: alive_bonus, weight: 1.0}
  - {type: control_cost, weight: 1.0e-3}
reset:
  position: {distribution: uniform, scale: 0.2}
  velocity: {distribution: uniform, scale: 0.2}
