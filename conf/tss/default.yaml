# TSS candidate library: constants over the alpha x dh grid plus ramps to neighbouring
# grid points (cart.tss.library). K = 12 constants + 34 ramps = 46 with these lists.
defaults:
  - schema
  - _self_

# Every value is the schema's default (TssConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
