# ANYbotics ANYmal C, approximated from primitives (about 50 kg in all).
defaults:
  - schema
  - _self_

name: anymal
link_radius: 0.04
abad_range: [-0.72, 0.49]
knee_range: [-2.6, 2.6]
# ANYmal's "X" stance: front knees bend backward, hind knees forward.
knee_sign: {HL: 1, HR: 1}  # the front knees keep the schema's -1
