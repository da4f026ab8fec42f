# python -m cart.replay log=PATH.mcap ckpt=PATH [topics=MAP.yaml] [scan_from_depth=true]
# The world keys (robot, task, tss, controller) must be those the model was trained with:
# they give the scan geometry and the library, and the checkpoint is refused otherwise.
defaults:
  - _self_
  - labelling
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

log: null  # an MCAP file of ROS 2 messages (record=mcap writes one per trial)
ckpt: null  # a model.pt from train.py
topics: null  # a topic-map YAML (README, "Robotics logs", the topic map); null: the topic names record=mcap writes
scan_from_depth: false  # build S_m from the depth image and the camera pose instead of the log's height scan
margin: null  # selection margin (J units); null: the checkpoint's own

hydra:
  output_subdir: null  # .hydra/ is written by the command once its config validates (cart.config.run_record)
  run:
    dir: outputs/replay/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
