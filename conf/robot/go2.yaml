# Unitree Go2, approximated from primitives (about 15 kg in all).
defaults:
  - schema
  - _self_

name: go2
source: builtin
trunk_size: [0.38, 0.093, 0.114]
trunk_mass: 8.0
hip_offset: [0.1934, 0.0465]
abad_offset: 0.0955
thigh_length: 0.213
shank_length: 0.213
foot_radius: 0.022
hip_mass: 0.68
thigh_mass: 1.0
shank_mass: 0.25
link_radius: 0.022
abad_range: [-1.05, 1.05]
hip_range: [-1.57, 3.49]
knee_range: [-2.72, -0.84]
knee_sign: {FL: -1, FR: -1, HL: -1, HR: -1}
kp: 80.0
kv: 2.5
torque_limit: 30.0
armature: 0.02
h0: 0.3
camera: {pos: [0.22, 0.0, 0.03], pitch_deg: 35.0, fovy_deg: 70.0, depth_max: 4.0}
