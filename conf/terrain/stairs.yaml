# Flights of steps up then down; riser height grows with difficulty.
name: stairs
kinds: [stairs]
surfaces: [{visual: concrete, physical: concrete}]
