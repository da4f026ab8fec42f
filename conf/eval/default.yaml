# Closed-loop evaluation (python -m cart.evaluate).
trials: 20  # per method and terrain
methods: [nominal, conservative, random, oracle, cart]
seed_offset: 1000000  # trial seeds start here: disjoint from the training shards' seeds
max_decisions: 70  # 28 s per trial: enough to reach the goal 13 m ahead at 0.6 m/s
workers: 2
conservative_alpha: 0.6
distance_horizon: 10.0  # s, for "distance in a fixed time"
bootstrap: 1000  # resamples for the confidence intervals
