# @package controller
# Spot tracks its commanded speed with the slower 0.4 s gait cycle (at 0.34 s it walks
# 20 % slow); chosen by measurement, see the issue-2 note.
period: 0.4
