# The model-based trot with a terrain-aware swing (cart.sim.control.trot): footholds moved
# off step edges, foot heights and swing clearance read from the course's height raster,
# as a robot with an elevation map would. The plain `trot` is blind (ground plane fitted
# to touchdowns), which is what the closed-loop results in the README were measured on.
defaults:
  - trot
  - _self_

terrain_aware: true
