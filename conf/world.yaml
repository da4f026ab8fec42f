# The simulated world every entry point builds: robot, course, controller, task, physics.
defaults:
  - robot: anymal
  - terrain: rough
  - surfaces: default
  - controller: trot
  - optional controller_tuning: ${robot}  # per-robot gait overrides, e.g. spot
  - task: traverse
  - physics: default
  - _self_

difficulty: 0.3  # terrain difficulty in [0, 1]
seed: 0
record: none  # also record each trial: mcap (ROS 2 topics) or rerun (.rrd), in <run dir>/recordings/
video: false  # also film each trial from a chase camera: walk.mp4, or <run dir>/videos/<trial>.mp4
video_distance: 2.5  # chase camera distance (m)
