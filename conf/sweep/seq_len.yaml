# @package _global_
# python train.py -m +sweep=seq_len : TSS sequence length 1, 2, 4 (each its own dataset).
hydra:
  sweeper:
    params:
      tss.seq_len: 1,2,4
