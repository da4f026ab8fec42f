# Training ground for the paradox studies: true snow, grass, ice and rubble (hidden stones
# under another look) on flat or rough tiles, and a share of tiles (paradox_rate) whose look
# is another of the four, so a model sees appearance and feel disagree. The studies drive
# snow_grass, grass_ice and grass_rubble.
defaults:
  - schema
  - _self_

name: paradox_train
kinds: [flat, rough]
order: random
tile_length_range: [1.5, 2.5]
paradox_rate: 0.3
surfaces:
  - {visual: snow, physical: snow}
  - {visual: grass, physical: grass}
  - {visual: ice, physical: ice}
  - {visual: rubble, physical: rubble}
