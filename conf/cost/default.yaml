# Rollout cost J = w_dq l_dq + w_track l_track + w_effort l_effort (paper eqs. 3-6), each
# term normalised per robot (cart.data.cost).
#
# tracking: the paper tracks against the commanded velocity alpha * v_ref. Measured here,
# that reading makes the slowest alpha the cheapest candidate at almost every decision
# (slow walking slips less and needs less torque, and tracks its own slow command well),
# so a learned selector would always crawl. Tracking against v_ref charges for not
# making progress and the best alpha then changes with terrain; it is the default.
# See the issue-3 note for the measurement (benchmarks/cost_readings.py).
defaults:
  - schema
  - _self_

w_dq: 1.0
w_track: 1.0
w_effort: 0.2
tracking: reference
fall_penalty: 5.0
