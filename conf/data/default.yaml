# Labelled-rollout datasets (python -m cart.generate) and their loading.
defaults:
  - schema
  - _self_

# Every value is the schema's default (DataConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
