# test/ros/data/pd_arm.yaml with stiff gains (kp 400 and 300 N m/rad): the PD torques
# reach the actuators' range (gear 2 x 100), so the control cost, taken on tau / gear,
# is far beyond the [-1, 1] of the position-mode command.
name: stiff_pd_arm
model: ../ros/data/pd_arm.xml
frame_skip: 2
episode_limit: 200
action:
  mode: position
  actuators:
    - {name: shoulder_motor, stiffness: 400.0, damping: 5.0, default: 0.3, scale: 0.5}
    - {name: elbow_motor, stiffness: 300.0, damping: 4.0, default: -0.4, scale: 0.8}
observation:
  - {type: joint_position, joints: [shoulder, elbow]}
  - {type: joint_velocity, joints: [shoulder, elbow]}
reward:
  - {type: alive_bonus, weight: 1.0}
  - {type: control_cost, weight: 1.0e-3}
reset:
  position: {distribution: uniform, scale: 0.5}
  velocity: {distribution: uniform, scale: 0.5}
