name: flat
kinds: [flat]
surfaces: [{visual: concrete, physical: concrete}]
