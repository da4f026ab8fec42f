# "Looks safe, is dangerous" over the learned Go2 policy (experiment=go2_powder): true grass,
# true deep powder snow and tiles that look like grass but are powder underfoot. On powder the
# policy falls at the faster commands and crosses at the slower ones, so a selector that trusts
# the grass look keeps a command that falls. Surfaces, ground and tile lengths vary with the seed.
defaults:
  - schema
  - _self_

name: grass_powder
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: powder, physical: powder}
  - {visual: grass, physical: powder}
