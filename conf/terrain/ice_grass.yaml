# "Looks dangerous, is safe" with ice's look: true ice, true grass, and tiles that look like
# ice but behave like grass. Over the learned Go2 policy ice's feel calls for a slower command
# and snow's does not (docs/paradox_go2.md), so there this is the direction in which a
# vision-only selector slows down for nothing. Surfaces, ground and tile lengths vary with the seed.
defaults:
  - schema
  - _self_

name: ice_grass
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: ice, physical: ice}
  - {visual: ice, physical: grass}
