# Named surface classes. A tile's look (visual) and feel (physical) are chosen
# independently, so a surface can look like snow and behave like grass.
defaults:
  - schema
  - _self_

visual:
  grass: {rgb: [0.28, 0.52, 0.18], speck_rgb: [0.16, 0.34, 0.10], speck_density: 0.35}
  snow: {rgb: [0.93, 0.94, 0.97], speck_rgb: [0.80, 0.85, 0.93], speck_density: 0.25}
  gravel: {rgb: [0.52, 0.50, 0.47], speck_rgb: [0.30, 0.29, 0.27], speck_density: 0.5}
  mud: {rgb: [0.36, 0.25, 0.15], speck_rgb: [0.25, 0.17, 0.10], speck_density: 0.3}
  concrete: {rgb: [0.68, 0.68, 0.66], speck_rgb: [0.58, 0.58, 0.56], speck_density: 0.15}
  mulch: {rgb: [0.45, 0.26, 0.14], speck_rgb: [0.62, 0.40, 0.22], speck_density: 0.45}
  ice: {rgb: [0.72, 0.84, 0.92], speck_rgb: [0.86, 0.93, 0.98], speck_density: 0.2, reflectance: 0.3}
  rubble: {rgb: [0.47, 0.42, 0.36], speck_rgb: [0.25, 0.22, 0.19], speck_density: 0.6}
  powder: {rgb: [0.97, 0.97, 1.00], speck_rgb: [0.88, 0.90, 0.97], speck_density: 0.1}
  # wind-packed snow: powder's white with the bluish shadows of its ripples
  drift: {rgb: [0.94, 0.95, 0.99], speck_rgb: [0.78, 0.84, 0.95], speck_density: 0.3}
physical:
  # friction: sliding coefficient. solref [timeconst, dampratio]: a larger timeconst is a
  # softer, deeper-sinking contact. Above ~0.012 s a 50 kg robot's sphere feet sink far
  # enough into heightfield cells to wedge and trip (measured), so "soft" stays below it.
  concrete: {friction: 0.9, solref: [0.008, 1.0]}
  gravel: {friction: 0.6, solref: [0.008, 1.0]}
  grass: {friction: 0.7, solref: [0.008, 1.0]}
  mulch: {friction: 0.65, solref: [0.01, 1.0]}
  mud: {friction: 0.45, solref: [0.01, 1.0], solimp: [0.85, 0.95, 0.002, 0.5, 2.0]}
  snow: {friction: 0.4, solref: [0.01, 1.0], solimp: [0.85, 0.95, 0.002, 0.5, 2.0]}
  # Glare ice: hard and slippery. On rough ground it spreads the oracle's choices (slower and
  # lower commands become best at times), where on grass it holds (1.0, +0.04) (README).
  ice: {friction: 0.1, solref: [0.008, 1.0]}
  # Stones and roots: bumps of +-10 cm in the ground (relief), shown where the tile looks like
  # rubble and hidden under another look (grass over rubble). There a slower command is best in
  # expected cost, where on flat grass the nominal speed is (README, the paradox section).
  rubble: {friction: 0.6, solref: [0.008, 1.0], relief: 0.10}
  # Deep powder snow: softer than snow, for the light Go2 (15 kg; ANYmal wedges above ~0.012 s).
  # Over the learned Go2 policy faster commands sink and trip on it, slower ones cross (docs/paradox_go2.md,
  # "Deep powder over the Go2 policy"): the surface on which slowing for the feel pays.
  powder: {friction: 0.4, solref: [0.017, 1.0], solimp: [0.85, 0.95, 0.002, 0.5, 2.0]}
  # A snowdrift: the same snow as powder, softer and deeper (a larger solref timeconst). Over the
  # learned Go2 policy the nominal command falls within about 2 s of walking onto it, 0.8 after
  # 3-4 s, 0.6 after 11-20 s and 0.4 not in 30 s (docs/paradox_go2.md, "Snowdrifts: a paradox that changes
  # the best command within one label"), so the danger shows inside one 1.6 s label, where
  # powder's hardly did. For the Go2 only, as powder. Its own look (visual: drift) keeps the natural
  # pair drift/drift, as every class has one.
  drift: {friction: 0.4, solref: [0.022, 1.0], solimp: [0.85, 0.95, 0.002, 0.5, 2.0]}
