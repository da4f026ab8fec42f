# Flights of steps up then down; riser height grows with difficulty.
defaults:
  - schema
  - _self_

name: stairs
kinds: [stairs]
surfaces: [{visual: concrete, physical: concrete}]
