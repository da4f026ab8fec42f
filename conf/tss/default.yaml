# TSS candidate library: constants over the alpha x dh grid plus ramps to neighbouring
# grid points (cart.tss.library). K = 12 constants + 34 ramps = 46 with these lists.
defaults:
  - schema
  - _self_

alphas: [0.6, 0.8, 1.0, 1.2]
dhs: [-0.04, 0.0, 0.04]
seq_len: 2
patterns: [constant, ramp]
step_at: 1
decision_dt: 0.4
