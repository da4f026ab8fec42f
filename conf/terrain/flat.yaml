defaults:
  - schema
  - _self_

name: flat
kinds: [flat]
surfaces: [{visual: concrete, physical: concrete}]
