# ANYbotics ANYmal C, approximated from primitives (about 50 kg in all).
defaults:
  - schema
  - _self_

name: anymal
source: builtin
trunk_size: [0.53, 0.27, 0.2]
trunk_mass: 38.0
hip_offset: [0.28, 0.12]
abad_offset: 0.0
thigh_length: 0.285
shank_length: 0.35
foot_radius: 0.03
hip_mass: 1.5
thigh_mass: 1.0
shank_mass: 0.5
link_radius: 0.04
abad_range: [-0.72, 0.49]
hip_range: [-2.0, 2.0]
knee_range: [-2.6, 2.6]
# ANYmal's "X" stance: front knees bend backward, hind knees forward.
knee_sign: {FL: -1, FR: -1, HL: 1, HR: 1}
kp: 300.0
kv: 8.0
torque_limit: 80.0
armature: 0.05
h0: 0.5
camera: {pos: [0.3, 0.0, 0.05], pitch_deg: 35.0, fovy_deg: 70.0, depth_max: 4.0}
