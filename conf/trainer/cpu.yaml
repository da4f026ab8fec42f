_target_: lightning.Trainer
accelerator: cpu
devices: 1
max_epochs: 30
log_every_n_steps: 5
deterministic: true
enable_progress_bar: true
default_root_dir: ${hydra:runtime.output_dir}
