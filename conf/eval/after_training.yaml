# The evaluation that ends python train.py: every baseline, fewer trials than
# cart.evaluate's default, on the run's terrain made harder than the training data.
defaults:
  - default
  - _self_

trials: 4
difficulties: [0.8]
