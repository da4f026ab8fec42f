# Boston Dynamics Spot, approximated from primitives (about 32 kg in all).
defaults:
  - schema
  - _self_

name: spot
trunk_size: [0.85, 0.24, 0.18]
trunk_mass: 16.5
hip_offset: [0.29785, 0.055]
abad_offset: 0.1108
thigh_length: 0.32
shank_length: 0.3365
foot_radius: 0.036
hip_mass: 1.68
thigh_mass: 2.34
shank_mass: 0.35
abad_range: [-0.785, 0.785]
hip_range: [-0.9, 2.29]
knee_range: [-2.79, -0.25]
kp: 250.0
kv: 6.0
torque_limit: 130.0
armature: 0.03
camera: {pos: [0.43, 0.0, 0.03]}
