# The paper's visual-texture paradox, "looks dangerous, is safe": true snow, true grass, and
# tiles that look like snow but behave like grass (friction and softness of grass). Every
# surface appears equally often in an order, over ground (flat or rough) and with tile
# lengths, that change with the seed.
defaults:
  - schema
  - _self_

name: snow_grass
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: snow, physical: snow}
  - {visual: grass, physical: grass}
  - {visual: snow, physical: grass}
