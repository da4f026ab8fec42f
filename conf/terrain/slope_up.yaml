# Ramps up to a crest and plateau, tile after tile; angle grows with difficulty.
defaults:
  - schema
  - _self_

name: slope_up
kinds: [slope_up, flat]
surfaces: [{visual: grass, physical: grass}]
