# Offline by default: no account or network needed; `wandb sync <run dir>/wandb/offline-*` later.
# logger=wandb logger.wandb.offline=false to log online.
wandb:
  _target_: lightning.pytorch.loggers.WandbLogger
  project: cart
  name: ${robot.name}-${terrain.name}
  save_dir: ${hydra:runtime.output_dir}
  offline: true
  log_model: false
