# @package _global_
# experiment=go2_drift with brake plans in the library: each faster command held one decision,
# then 0.4 for the rest of the 1.6 s label. A held constant prices walking onto a hidden drift at
# speed; a brake plan prices only the first 0.4 s at speed, which is all TSS applies before it
# re-plans (docs/paradox_go2.md, "Three levers on the drift recipe"). Every run that loads its model composes the same experiment
# (the library hash is checked). The vision-only comparison model: the same command with
# ablation=no_proprio.
defaults:
  - go2_drift

tss:
  patterns: [constant, ramp, brake]
tags: [go2, onnx_policy, paradox, drift, long_horizon, brake]
