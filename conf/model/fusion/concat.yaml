# The no_attention ablation: concatenate the exteroceptive embeddings, then an MLP.
_target_: cart.modules.fusion.ConcatFusion
_partial_: true
out_dim: 256
