# The unlimited-actuator arm in effort mode: refused when the task loads (no action bound).
name: unlimited_arm_effort
model: unlimited_arm.xml
action:
  actuators: [shoulder_motor, elbow_motor]
observation:
  - {type: joint_position, joints: [shoulder, elbow]}
  - {type: joint_velocity, joints: [shoulder, elbow]}
