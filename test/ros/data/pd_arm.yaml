# A position-mode task for test/ros/position_targets.test: the arm holds a pose through
# PD targets. One MuJoCo step per environment step, so a step's PD torque is that of the
# state before it.
name: pd_arm
model: pd_arm.xml
frame_skip: 1
episode_limit: 1000
action:
  mode: position
  actuators:
    - {name: shoulder_motor, stiffness: 10.0, damping: 0.5, default: 0.3, scale: 0.5}
    - {name: elbow_motor, stiffness: 6.0, damping: 0.2, default: -0.4, scale: 0.8}
observation:
  - {type: joint_position, joints: [shoulder, elbow]}
  - {type: joint_velocity, joints: [shoulder, elbow]}
reward:
  - {type: alive_bonus, weight: 1.0}
  - {type: control_cost, weight: 1.0e-3}
reset:
  position: {distribution: uniform, scale: 0.2}
  velocity: {distribution: uniform, scale: 0.2}
