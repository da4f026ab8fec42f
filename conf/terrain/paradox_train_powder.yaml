# Training ground for experiment=go2_powder: true grass, deep powder snow, snow and ice on flat
# or rough tiles, with 30 % paradox tiles (one of the four looks over another's feel), so the
# model sees grass-looking powder and powder-looking grass.
defaults:
  - schema
  - _self_

name: paradox_train_powder
kinds: [flat, rough]
order: random
tile_length_range: [1.5, 2.5]
paradox_rate: 0.3
surfaces:
  - {visual: grass, physical: grass}
  - {visual: powder, physical: powder}
  - {visual: snow, physical: snow}
  - {visual: ice, physical: ice}
