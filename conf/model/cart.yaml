# CART (paper section 3.2-3.3): f_v, f_m, f_p -> Attn(z_v, z_m) = c_t -> S_hat = [c_t; z_p]
# -> g(z_xi, S_hat) for every library sequence. An ablation sets an encoder to null.
defaults:
  - fusion: attention  # ablation no_attention overrides /model/fusion with concat
  - _self_

_target_: cart.modules.cart_module.CARTModule
visual:
  _target_: cart.modules.visual.VisualEncoder
  in_channels: ${cart.input_width:visual}  # input widths follow the observation spec
  channels: [32, 64, 128]
  out_dim: 256
mesh:
  _target_: cart.modules.mesh.MeshEncoder
  in_dim: ${cart.input_width:mesh}  # task.scan_rows x task.scan_cols
  hidden: 256
  out_dim: 256
proprio:
  _target_: cart.modules.proprio.ProprioEncoder
  in_dim: ${cart.input_width:proprio}  # one S_p row (cart.config.observation_spec)
  hidden: 128
  out_dim: 256
sequence_encoder:
  _target_: cart.modules.sequence.SequenceEncoder
  _partial_: true
  hidden: 64
  out_dim: 64
scorer:
  _target_: cart.modules.scorer.Scorer
  _partial_: true
  hidden: 256
optimizer:
  _target_: torch.optim.Adam
  _partial_: true
  lr: 1.0e-3
  weight_decay: 1.0e-5
loss:
  kind: listwise  # listwise | pairwise | regression
  temperature: 0.5  # of softmax(-J / T) on per-sample standardised costs
  margin: 0.1  # pairwise: minimum standardised cost gap of a ranked pair
  standardise: plain  # plain | robust: scale by the candidates that do not fall (cart.modules.losses)
  fall_weight: 0.0  # > 0: a fall-probability head, trained on the `fell` labels (BCE)
  gain_weight: 0.0  # > 0: a cost-advantage head, J_k - J_nominal in J units (Huber); selection then uses both
  gain_scale: 0.1  # J units of the advantage loss's quadratic zone
fall_cost: ${cost.fall_penalty}  # J of a fall: weighs the predicted fall probability in selection
ext_dropout: 0.2  # probability of training a sample blind: c_t = 0
seed: ${seed}
