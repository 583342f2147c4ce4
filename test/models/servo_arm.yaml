# A task on the position-servo arm: refused when it loads (test/sim/environment_test.cpp).
name: servo_arm
model: servo_arm.xml
action:
  actuators: [shoulder_servo, elbow_servo]
observation:
  - {type: joint_position, joints: [shoulder, elbow]}
  - {type: joint_velocity, joints: [shoulder, elbow]}
