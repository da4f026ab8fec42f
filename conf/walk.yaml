# python -m cart.sim.walk: walk with a fixed (alpha, dh) command and print metrics.
defaults:
  - _self_
  - world
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

duration: 20.0  # seconds of walking (the episode also ends at the goal or on a fall)
speed: 0.6  # reference speed v_ref (m/s)
alpha: 1.0  # velocity scale: v_cmd = alpha * v_ref
dh: 0.0  # body-height offset: h_cmd = h0 + dh

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
