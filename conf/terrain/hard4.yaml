# The paper's four evaluation terrains (box, rough, slope up, slope down) as one mixed
# course: what the hard-terrain comparison trains on, at easier difficulties.
defaults:
  - schema
  - _self_

name: hard4
kinds: [rough, boxes, slope_up, slope_down]
order: random
surfaces:
  - {visual: grass, physical: grass}
  - {visual: gravel, physical: gravel}
  - {visual: mulch, physical: mulch}
