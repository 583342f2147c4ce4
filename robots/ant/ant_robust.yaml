# The ant (ant.yaml beside this file, a floating base) made for a robot that is not its
# model: the observation adds the last action, and training draws the model, noisy
# sensors (joints and the base's IMU-like velocities, legged_gym's scales: joint position
# 0.01 rad, joint velocity 0.75 rad/s as hopper_robust, base linear velocity 0.1 m/s, base
# angular velocity 0.2 rad/s), motor latency and sideways pushes. Its own name (observation
# 35, ant's 27). Format: config/tasks.md ("Randomisation, noise, delay and pushes").
# Train: ./trpo train --task-file robots/ant/ant_robust.yaml
name: ant_robust
model: ant.xml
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
  - {type: body_mass, bodies: all, range: [0.8, 1.2]}
  - {type: body_added_mass, bodies: [torso], range: [-0.1, 0.3]}    # kg (torso 0.33 kg)
  - {type: geom_friction, geoms: all, range: [0.5, 1.5]}
  - {type: actuator_strength, actuators: all, range: [0.9, 1.1], per_element: true}
observation_noise:
  - {type: joint_position, scale: 0.01}
  - {type: joint_velocity, scale: 0.75}
  - {type: base_linear_velocity, scale: 0.1}
  - {type: base_angular_velocity, scale: 0.2}
action_delay: [0.0, 0.02]
perturbation:
  - {type: velocity, body: torso, axes: [x, y], range: [-0.5, 0.5], interval: [3, 6]}
