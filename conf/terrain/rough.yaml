# Random rough ground; bump amplitude grows with difficulty (ranges.rough_amplitude).
defaults:
  - schema
  - _self_

name: rough
kinds: [rough]
order: random
surfaces:
  - {visual: grass, physical: grass}
  - {visual: gravel, physical: gravel}
  - {visual: mulch, physical: mulch}
