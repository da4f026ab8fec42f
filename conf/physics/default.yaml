# 500 Hz physics, 50 Hz low-level control (the paper's timing).
defaults:
  - schema
  - _self_

# Every value is the schema's default (PhysicsConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
