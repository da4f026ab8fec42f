# @package _global_
# "Looks safe, is dangerous" where slowing pays: experiment=go2_paradox's recipe over the learned
# Go2 policy, trained on grass, deep powder snow, snow and ice with 30 % paradox tiles, its
# margin chosen under the hold rule on validation courses of grass_powder. Over this policy the
# nominal command falls on powder and a slower one crosses (docs/paradox_go2.md, "Deep powder over the Go2
# policy"). The vision-only comparison model: the same command with ablation=no_proprio.
defaults:
  - go2_paradox
  - override /terrain: paradox_train_powder

eval:
  terrains: [grass_powder]
  hold: true
tags: [go2, onnx_policy, paradox, powder]
