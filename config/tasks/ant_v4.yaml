# Gymnasium's Ant-v4 exactly (gymnasium/envs/mujoco/ant_v4.py, default arguments), on
# Gymnasium's model (robots/ant/ant.xml: the same physics, test/sim/model_test.cpp).
# Observation 27 = qpos[2:] (torso z, quaternion w x y z, 8 joint angles) and qvel (the
# free joint's linear velocity IN THE WORLD FRAME, its angular velocity in the body
# frame, 8 joint velocities), in the model's order; contact forces off. A benchmark:
# returns compare with published Ant-v4 numbers. The deployable ant is robots/ant.
name: ant_v4
model: ../../robots/ant/ant.xml
frame_skip: 5                        # dt = 5 x 0.01 s
episode_limit: 1000
action:
  actuators: [hip_4_motor, ankle_4_motor, hip_1_motor, ankle_1_motor, hip_2_motor, ankle_2_motor,
              hip_3_motor, ankle_3_motor]        # controls in [-1, 1], gear 150 N m
observation:
  - {type: base_height}
  - {type: base_orientation, form: qpos}          # w x y z as integrated (Gymnasium's sign)
  - {type: joint_position, joints: [hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]}
  - {type: base_linear_velocity, frame: world}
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
