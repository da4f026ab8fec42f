# "Looks safe, is dangerous" on snowdrifts (experiment=go2_drift): true grass, true drifts and
# tiles that look like grass but are a drift underfoot. There the nominal command and 0.8 fall
# within a few seconds and 0.4 does not, so a selector that keeps grass's command on the grass look
# falls inside the tile. Surfaces, ground and tile lengths vary with the seed.
defaults:
  - schema
  - _self_

name: grass_drift
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: drift, physical: drift}
  - {visual: grass, physical: drift}
