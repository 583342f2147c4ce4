# The Ant-v4 task (config/tasks/ant_v4.yaml: Gymnasium Ant-v4's reward, termination and
# reset) made for a robot that is not its model, as config/tasks/hopper_robust.yaml makes
# the hopper's: the observation adds the last action, and training draws the model, noisy
# sensors, motor latency and pushes at the sim-to-real tool kits' scales. Its own name, so
# its policies (observation 35) never mix with ant_v4's (27).
# Scales: masses and friction cover the held-out grid (mass x0.8-1.2, friction x0.6-1.4);
# motor strength x[0.9, 1.1] and delay [0, 20] ms as the tool kits; observation noise at
# legged_gym's noise_scales (the held-out grid's level 1, sim/robustness_evaluation.h):
# joint positions 0.01 rad, joint velocities 1.5 rad/s (this task clips none), base
# linear velocity 0.1 m/s, angular velocity 0.2 rad/s, orientation 0.05, height 0.01 m.
# Pushes in both horizontal axes (a floating base). Format: config/tasks.md
# ("Randomisation, noise, delay and pushes").
name: ant_v4_robust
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
  - {type: body_mass, bodies: all, range: [0.8, 1.2]}               # one scale for the robot
  - {type: body_mass, bodies: all, range: [0.95, 1.05], per_element: true}   # and per body
  - {type: geom_friction, geoms: all, range: [0.5, 1.5]}
  - {type: actuator_strength, actuators: all, range: [0.9, 1.1], per_element: true}
observation_noise:
  - {type: base_height, scale: 0.01}                                # m, uniform
  - {type: base_orientation, scale: 0.05}                           # quaternion entries
  - {type: joint_position, scale: 0.01}                             # rad
  - {type: base_linear_velocity, scale: 0.1}                        # m/s
  - {type: base_angular_velocity, scale: 0.2}                       # rad/s
  - {type: joint_velocity, scale: 1.5}                              # rad/s
action_delay: [0.0, 0.02]                                           # s
perturbation:
  - {type: velocity, body: torso, axes: [x, y], range: [-0.5, 0.5], interval: [3, 6]}   # m/s, s
