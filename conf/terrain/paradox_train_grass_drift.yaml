# Training ground for the snowdrift courses (grass_drift, drift_grass): true grass and drifts on
# flat or rough tiles with 40 % paradox tiles (either look over the other's feel), as
# paradox_train_grass_powder is for powder.
defaults:
  - schema
  - _self_

name: paradox_train_grass_drift
kinds: [flat, rough]
order: random
tile_length_range: [1.5, 2.5]
paradox_rate: 0.4
surfaces:
  - {visual: grass, physical: grass}
  - {visual: drift, physical: drift}
