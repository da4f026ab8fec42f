# Discrete raised blocks; their height grows with difficulty (ranges.box_height).
defaults:
  - schema
  - _self_

name: boxes
kinds: [boxes]
surfaces: [{visual: concrete, physical: concrete}, {visual: gravel, physical: gravel}]
