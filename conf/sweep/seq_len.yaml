# @package _global_
# python train.py -m +sweep=seq_len : TSS sequence length 1, 2, 4 (each its own dataset).
defaults:
  - override /hydra/launcher: joblib

hydra:
  launcher:
    n_jobs: 2
  sweeper:
    params:
      tss.seq_len: 1,2,4
