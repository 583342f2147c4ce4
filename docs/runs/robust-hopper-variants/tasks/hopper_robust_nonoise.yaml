# Ablation of config/tasks/hopper_robust.yaml (docs/runs/robust-hopper-variants): no
# observation noise (what does the noise cost the nominal-model return?)
# The hopper task (config/tasks/hopper.yaml: Gymnasium Hopper-v4's reward, termination
# and reset) made for a robot that is not its model: the observation adds the last
# action (the policy can tell its own command from the robot's response under delay),
# and training draws the model, noisy sensors, motor latency and pushes at the sim-to-real
# tool kits' scales. Its own name, so its policies (observation 14) never mix with hopper's
# (11); a policy trained here deploys on the nominal robot through policy_node (which adds
# no noise) and on a simulator running this task with EnvironmentSettings::nominal.
# Scales: masses and friction cover the held-out grid (mass x0.8-1.2, friction x0.6-1.4);
# motor strength x[0.9, 1.1] and delay [0, 20] ms as the tool kits; joint position noise
# 0.01 (legged_gym); joint velocity noise 0.75: legged_gym's 1.5 rad/s is 7.5 % of its
# velocity normaliser's range (1 / 0.05 = 20 rad/s), and 7.5 % of this task's clip of 10 is
# 0.75. Format: config/tasks.md ("Randomisation, noise, delay and pushes").
name: hopper_robust_nonoise
model: ../../../../urdf/hopper.xml
frame_skip: 4
episode_limit: 1000
action:
  actuators: [thigh_motor, leg_motor, foot_motor]   # controls in [-1, 1], gear 200 N m
observation:
  - {type: joint_position, joints: [rootz, rooty, thigh_joint, leg_joint, foot_joint]}
  - type: joint_velocity
    joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]
    clip: 10
  - {type: last_action}
reward:
  - {type: forward_velocity, joint: rootx, weight: 1.0}       # per m/s
  - {type: control_cost, weight: 1.0e-3}                      # per control^2
  - {type: alive_bonus, weight: 1.0}                          # per step
termination:
  healthy:
    - {type: joint_position, joints: [rootz], range: [0.7, .inf], unit: m}
    - {type: joint_position, joints: [rooty], range: [-0.2, 0.2], unit: rad}
    - {type: joint_position, joints: [rooty, thigh_joint, leg_joint, foot_joint], range: [-100, 100]}
    - type: joint_velocity
      joints: [rootx, rootz, rooty, thigh_joint, leg_joint, foot_joint]
      range: [-100, 100]
reset:
  position: {distribution: uniform, scale: 5.0e-3}
  velocity: {distribution: uniform, scale: 5.0e-3}
randomization:
  - {type: body_mass, bodies: all, range: [0.8, 1.2]}               # one scale for the robot
  - {type: body_mass, bodies: all, range: [0.95, 1.05], per_element: true}   # and per body
  - {type: geom_friction, geoms: all, range: [0.5, 1.5]}
  - {type: actuator_strength, actuators: all, range: [0.9, 1.1], per_element: true}
action_delay: [0.0, 0.02]                                           # s
perturbation:
  - {type: velocity, body: torso, axes: [x], range: [-0.5, 0.5], interval: [3, 6]}   # m/s, s
