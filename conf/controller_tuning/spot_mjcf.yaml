# @package controller
# Spot tracks its commanded speed with the slower 0.4 s gait cycle (at 0.34 s it walks
# 20 % slow); chosen by measurement on flat ground.
period: 0.4
