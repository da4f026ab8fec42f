# From a plateau over the crest and down; angle grows with difficulty.
defaults:
  - schema
  - _self_

name: slope_down
kinds: [slope_down, flat]
surfaces: [{visual: grass, physical: grass}]
