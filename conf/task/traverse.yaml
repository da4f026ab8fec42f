# Point-to-point traversal (cart.data.task.TraversalTask).
defaults:
  - schema
  - _self_

speed: 0.6
image_height: 72
image_width: 128
