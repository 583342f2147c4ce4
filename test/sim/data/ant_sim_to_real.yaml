# Test task: the ant (robots/ant, a floating base) with pushes on its base, a randomised
# model, sensor noise, delay and the last action (environment_test). Format: config/tasks.md.
name: ant_sim_to_real
model: ../../../robots/ant/ant.xml
frame_skip: 5                        # dt = 5 x 0.01 s
episode_limit: 1000
action:
  actuators: [hip_4_motor, ankle_4_motor, hip_1_motor, ankle_1_motor, hip_2_motor, ankle_2_motor,
              hip_3_motor, ankle_3_motor]        # controls in [-1, 1], gear 150 N m
observation:
  - {type: base_height}
  - {type: base_orientation, form: quaternion}
  - {type: joint_position, joints: [hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]}
  - {type: base_linear_velocity}
  - {type: base_angular_velocity}
  - {type: joint_velocity, joints: [hip_1, ankle_1, hip_2, ankle_2, hip_3, ankle_3, hip_4, ankle_4]}
  - {type: last_action}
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
randomization:
  - {type: body_added_mass, bodies: [torso], range: [-0.1, 0.3]}
  - {type: geom_friction, geoms: all, range: [0.5, 1.25], per_element: true}
observation_noise:
  - {type: base_angular_velocity, scale: 0.2, distribution: normal}
  - {type: joint_position, scale: 0.01}
action_delay: [0.005, 0.02]
perturbation:
  - {type: velocity, body: torso, axes: [x, y], range: [-1, 1], interval: [0.3, 0.6]}
