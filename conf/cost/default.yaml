# Rollout cost J = w_dq l_dq + w_track l_track + w_effort l_effort (paper eqs. 3-6), each
# term normalised per robot (cart.data.cost).
#
# tracking: "commanded" is the paper's literal eq. 5 (||alpha v_ref - v||); "reference"
# tracks the task's v_ref (||v_ref - v||). Measured with benchmarks/cost_readings.py
# (ANYmal, 2 episodes x 12 decisions per terrain, d in [0, 0.6]): neither reading makes
# the slowest alpha the cheapest everywhere (commanded: 0-12 % of decisions, reference:
# 0-8 %), but under "commanded" the cheapest alpha scatters over 0.8-1.2 even on flat
# ground, where nothing calls for a change, while "reference" keeps alpha = 1 on flat
# and snow_grass in 92-100 % of decisions and moves off it on rough, boxes and slopes.
# The labels then say something about the terrain, so "reference" is the default.
defaults:
  - schema
  - _self_

# Every value is the schema's default (CostConfig in cart/config/schema.py, the one source of defaults);
# list here only what should differ. `python train.py --cfg job` prints the composed values.
