# Model-based trot (cart.sim.control.trot.TrotController); the robot and its compiled
# layout are passed at instantiation.
defaults:
  - schema
  - _self_

# Every value is the schema's default (TrotConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
