# @package _global_
# experiment=go2_powder on the course's own two feels with a twice longer label horizon: training
# ground of grass and deep powder with 40 % paradox tiles (terrain=paradox_train_grass_powder), and
# sequences of 4 decisions (1.6 s) instead of 2, so a label sees more of what holding a speed on
# powder leads to (docs/paradox_go2.md, "A longer label horizon"). Every run that loads its model (selection_rule.py,
# paradox.py, studies, evaluate) must compose the same experiment: the library hash is checked.
# The vision-only comparison model: the same command with ablation=no_proprio.
defaults:
  - go2_powder
  - override /terrain: paradox_train_grass_powder

tss:
  seq_len: 4
tags: [go2, onnx_policy, paradox, powder, long_horizon]
