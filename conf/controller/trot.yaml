# Model-based trot (cart.sim.control.trot.TrotController); the robot and its compiled
# layout are passed at instantiation.
defaults:
  - schema
  - _self_

_target_: cart.sim.control.trot.TrotController
# 0.34 s: at 0.4 s ANYmal fell on difficulty-0.3 boxes in 5 of 10 seeds, at 0.34 s in 0 of 10
# (see the issue-2 note). Per-robot values live in conf/controller_tuning/.
period: 0.34
swing_fraction: 0.5
swing_height: 0.19  # fraction of leg length: 0.12 m on ANYmal, 0.08 m on Go2
raibert_gain: 0.15
level_gain: 0.5
height_damping: 1.5
# Roll/pitch moment gains per (body weight x hip x-offset).
tilt_kp: 1.8
tilt_kd: 0.29
