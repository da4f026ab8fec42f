# Unitree Go2, approximated from primitives (about 15 kg in all).
defaults:
  - schema
  - _self_

name: go2
trunk_size: [0.38, 0.093, 0.114]
trunk_mass: 8.0
hip_offset: [0.1934, 0.0465]
abad_offset: 0.0955
thigh_length: 0.213
shank_length: 0.213
foot_radius: 0.022
hip_mass: 0.68
shank_mass: 0.25
link_radius: 0.022
abad_range: [-1.05, 1.05]
hip_range: [-1.57, 3.49]
knee_range: [-2.72, -0.84]
kp: 80.0
kv: 2.5
torque_limit: 30.0
armature: 0.02
h0: 0.3
camera: {pos: [0.22, 0.0, 0.03]}
