defaults:
  - schema
  - _self_

name: flat
surfaces: [{visual: concrete, physical: concrete}]
