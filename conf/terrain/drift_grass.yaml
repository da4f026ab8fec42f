# "Looks dangerous, is safe" on snowdrifts (experiment=go2_drift): true grass, true drifts and tiles
# that look like a drift but are firm grass underfoot, where a selector that trusts the look
# crawls at the drift's slow command for nothing. Seeded as grass_drift.
defaults:
  - schema
  - _self_

name: drift_grass
kinds: [flat, rough]
order: shuffle
tile_length_range: [1.5, 2.5]
surfaces:
  - {visual: grass, physical: grass}
  - {visual: drift, physical: drift}
  - {visual: drift, physical: grass}
