# Closed-loop evaluation (python -m cart.evaluate; the end of python train.py).
defaults:
  - schema
  - _self_

# Every value is the schema's default (EvalConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
