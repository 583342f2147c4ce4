# A quadruped with a floating base: Gymnasium's Ant (model: ant.xml beside this file,
# MIT licence), with Ant-v4's reward, termination and reset, and an observation (26) that
# a robot's own sensors give: base height, the gravity direction in the base frame (what
# an IMU's orientation gives whatever its yaw reference, and the same for q and -q), the
# 8 joint angles, the base velocities IN THE BASE FRAME (Ant-v4 gives the world frame and
# the quaternion: config/tasks/ant_v4.yaml is that benchmark) and the joint velocities.
# Contact forces are left out, as in Ant-v4's default.
# Format: config/tasks.md. Train: ./trpo train --task-file robots/ant/ant.yaml
name: ant
model: ant.xml
frame_skip: 5                        # dt = 5 x 0.01 s
episode_limit: 1000
action:
  actuators: [hip_4_motor, ankle_4_motor, hip_1_motor, ankle_1_motor, hip_2_motor, ankle_2_motor,
              hip_3_motor, ankle_3_motor]        # controls in [-1, 1], gear 150 N m
observation:
  - {type: base_height}
  - {type: base_orientation, form: gravity}
  - {type: joint_position, joints: [hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]}
  - {type: base_linear_velocity}
  - {type: base_angular_velocity}
  - {type: joint_velocity, joints: [hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]}
reward:
  - {type: forward_velocity, body: torso, axis: x, weight: 1.0}   # per m/s
  - {type: control_cost, weight: 0.5}                             # per control^2
  - {type: alive_bonus, weight: 1.0}                              # per step
termination:
  healthy:
    - {type: base_height, range: [0.2, 1.0]}                      # m
reset:
  position: {distribution: uniform, scale: 0.1}
  velocity: {distribution: normal, scale: 0.1}
