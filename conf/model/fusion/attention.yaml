# Multi-head attention over the exteroceptive tokens (z_v, z_m); input widths come from
# the encoders present.
_target_: cart.modules.fusion.AttentionFusion
_partial_: true
dim: 256
heads: 4
out_dim: 256
