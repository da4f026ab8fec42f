# Point-to-point traversal (cart.data.task.TraversalTask).
defaults:
  - schema
  - _self_

time_limit: 30.0
speed: 0.6
image_height: 72
image_width: 128
