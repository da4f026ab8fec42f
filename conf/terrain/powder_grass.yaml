# "Looks dangerous, is safe" with deep powder's look over the learned Go2 policy
# (experiment=go2_powder): true grass, true powder, and tiles that look like powder but are firm
# grass underfoot. On powder the policy crosses only at the slower command (docs/paradox_go2.md, "Deep powder
# over the Go2 policy"), so a selector that trusts the look slows down here for nothing.
# Surfaces, ground and tile lengths vary with the seed.
defaults:
  - schema
  - _self_

name: powder_grass
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: powder, physical: powder}
  - {visual: powder, physical: grass}
