# @package _global_
# Paper Fig. 1, the visual-texture paradox: a course of true snow, true grass and grass
# that looks like snow (terrain=grass_ice: the reverse, grass that is ice underfoot;
# terrain=grass_rubble: grass over hidden stones). Context centroids of snow and grass from labelled runs; along a
# traversal, which centroid the context is nearest to, and when it switches on the
# paradox tile. python -m cart.experiments.snow_grass ckpt=<python train.py experiment=anymal_snow_grass>/model.pt
# The shared study settings are conf/study.yaml; experiment=paper adds the paper's scale, and
# experiment=go2_paradox runs it over the learned Go2 policy (robot ANYmal unless an experiment says).
defaults:
  - /study
  - _self_
  - /experiment: null  # experiment=paper on the command line: the paper's scale, over the study's settings
  - override /terrain: snow_grass

difficulty: 0.3  # rough tiles of +-5 cm under the surfaces: on ice there the nominal command falls (README)
study:
  name: snow_grass
  calibration_runs: 2  # runs per pure surface (true snow, true grass) for the centroids
  calibration_decisions: 25
  traversals: 3  # runs over the snow / grass / snow-looking-grass course
  traversal_decisions: 70  # 28 s: the whole 14-18 m course at 0.6 m/s
  seed_offset: 4000000  # calibration +0.., traversals +1000.., comparison courses +2000..: none in training or eval sets
  # the comparison on held-out paradox courses: each method drives the same compare_trials courses
  methods: [nominal, cart, oracle]  # add vision_only with vision_only_ckpt (train.py ... ablation=no_proprio)
  compare_trials: 3
  compare_courses: null  # or seeds from trials.csv, e.g. [4002000,4002004]: rerun just those courses (in place of compare_trials)
  vision_only_ckpt: null
  results_json: null  # also write the JSON line here, e.g. benchmarks/results/paradox.json
  workers: 2
hydra:
  job:
    name: snow_grass
