# A URDF robot with a mesh and a declared motor, for the read-only model folder test.
name: mesh_arm
model: mesh_arm.urdf
frame_skip: 2
episode_limit: 100
action:
  actuators:
    - {name: shoulder_motor, joint: shoulder, gear: 5, control_range: [-1, 1]}
observation:
  - {type: joint_position, joints: [shoulder]}
  - {type: joint_velocity, joints: [shoulder]}
reward:
  - {type: alive_bonus, weight: 1.0}
reset:
  position: {distribution: uniform, scale: 0.1}
