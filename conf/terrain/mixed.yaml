# Every tile kind and surface in a random order.
defaults:
  - schema
  - _self_

name: mixed
kinds: [rough, boxes, slope_up, slope_down, stairs, flat]
order: random
num_tiles: 8
surfaces:
  - {visual: grass, physical: grass}
  - {visual: gravel, physical: gravel}
  - {visual: mud, physical: mud}
  - {visual: snow, physical: snow}
  - {visual: mulch, physical: mulch}
