# Training ground matched to the powder paradox courses (grass_powder, powder_grass): true grass
# and deep powder snow on flat or rough tiles, with 40 % paradox tiles (either look over the
# other's feel). Over four feels (paradox_train_powder) grass-looking powder is under 1 % of the
# samples; here it is about a tenth, so a model sees that paradox as often as the courses show it.
defaults:
  - schema
  - _self_

name: paradox_train_grass_powder
kinds: [flat, rough]
order: random
tile_length_range: [1.5, 2.5]
paradox_rate: 0.4
surfaces:
  - {visual: grass, physical: grass}
  - {visual: powder, physical: powder}
