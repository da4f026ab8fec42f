# The reverse paradox, "looks safe, is dangerous": true grass, true ice, and tiles that look
# like grass but behave like ice. Surfaces, ground (flat or rough) and tile lengths vary
# with the seed as on snow_grass.
defaults:
  - schema
  - _self_

name: grass_ice
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: ice, physical: ice}
  - {visual: grass, physical: ice}
