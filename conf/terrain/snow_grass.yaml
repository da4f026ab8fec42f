# The paper's visual-texture paradox: true snow, true grass, and tiles that look like
# snow but behave like grass (friction and softness of grass).
defaults:
  - schema
  - _self_

name: snow_grass
surfaces:
  - {visual: snow, physical: snow}
  - {visual: grass, physical: grass}
  - {visual: snow, physical: grass}
