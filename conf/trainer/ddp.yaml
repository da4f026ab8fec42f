defaults:
  - gpu
  - _self_

devices: 2
strategy: ddp
sync_batchnorm: true
