# 500 Hz physics, 50 Hz low-level control (the paper's timing).
defaults:
  - schema
  - _self_

timestep: 0.002
control_substeps: 10
integrator: implicitfast
