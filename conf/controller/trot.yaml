# Model-based trot (cart.sim.control.trot.TrotController); the robot and its compiled
# layout are passed at instantiation.
defaults:
  - schema
  - _self_

_target_: cart.sim.control.trot.TrotController
period: 0.4
swing_fraction: 0.5
swing_height: 0.12
raibert_gain: 0.15
level_gain: 0.5
height_damping: 1.5
tilt_kp: 0.5
tilt_kd: 0.08
