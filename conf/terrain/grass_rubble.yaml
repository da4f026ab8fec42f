# "Looks safe, is dangerous" through the ground's shape: true grass (flat), true rubble (its
# +-10 cm stones seen, by the camera and the height scan) and grass-looking rubble (a smooth
# grass look over the same stones: felt by the feet, seen by nothing). Order and tile lengths
# vary with the seed; the ground under the surfaces is flat (the default kinds), so the stones are
# the only relief.
defaults:
  - schema
  - _self_

name: grass_rubble
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: rubble, physical: rubble}
  - {visual: grass, physical: rubble}
