model_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${hydra:runtime.output_dir}/checkpoints
  filename: "epoch{epoch:03d}-regret{val/regret:.4f}"
  auto_insert_metric_name: false
  monitor: val/regret
  mode: min
  save_top_k: 1
  save_weights_only: false
last_checkpoint:  # the latest epoch, always: what ckpt_path= resumes from
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${hydra:runtime.output_dir}/checkpoints
  filename: last
  enable_version_counter: false
  save_top_k: 1
early_stopping:
  _target_: lightning.pytorch.callbacks.EarlyStopping
  monitor: val/regret
  mode: min
  patience: 15
learning_rate_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: epoch
progress_bar:
  _target_: lightning.pytorch.callbacks.RichProgressBar
closed_loop:  # a few trials driven by the model being trained (cart.eval.callback); null disables
  _target_: cart.eval.callback.ClosedLoopEvaluation
  every_n_epochs: 10
  trials: 2
  methods: [nominal, cart]
  difficulty: null  # null: the run's difficulty
  max_decisions: 15  # 6 s per trial
  seed_offset: 2000000  # disjoint from training and from python -m cart.evaluate
