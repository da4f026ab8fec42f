# Point-to-point traversal (cart.sim.task.TraversalTask).
defaults:
  - schema
  - _self_

# Every value is the schema's default (TaskConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
