ckpt: null
study:
  name: dq_vibration
  workers: 2
  speeds:
  - 0.2
  - 0.4
  - 0.6
  - 0.8
  offsets:
  - 0.0
  - 0.01
  - 0.02
  - 0.03
  - 0.04
  seeds: 3
  duration: 8.0
robot:
  name: anymal
  source: builtin
  trunk_size:
  - 0.53
  - 0.27
  - 0.2
  trunk_mass: 38.0
  hip_offset:
  - 0.28
  - 0.12
  abad_offset: 0.0
  thigh_length: 0.285
  shank_length: 0.35
  foot_radius: 0.03
  hip_mass: 1.5
  thigh_mass: 1.0
  shank_mass: 0.5
  link_radius: 0.04
  abad_range:
  - -0.72
  - 0.49
  hip_range:
  - -2.0
  - 2.0
  knee_range:
  - -2.6
  - 2.6
  knee_sign:
    FL: -1
    FR: -1
    HL: 1
    HR: 1
  kp: 300.0
  kv: 8.0
  torque_limit: 80.0
  armature: 0.05
  joint_damping: 0.0
  foot_friction: 0.8
  h0: 0.5
  camera:
    pos:
    - 0.3
    - 0.0
    - 0.05
    pitch_deg: 35.0
    fovy_deg: 70.0
    depth_max: 4.0
  mjcf: null
terrain:
  name: flat
  kinds:
  - flat
  surfaces:
  - visual: concrete
    physical: concrete
  order: cycle
  num_tiles: 6
  tile_length: 2.0
  width: 4.0
  resolution: 0.04
  start_length: 2.0
  finish_length: 2.0
  start_surface:
    visual: concrete
    physical: concrete
  ranges:
    rough_amplitude:
    - 0.01
    - 0.14
    rough_cell: 0.2
    box_height:
    - 0.02
    - 0.16
    box_size:
    - 0.3
    - 0.6
    box_fill: 0.35
    slope_deg:
    - 3.0
    - 22.0
    stair_height:
    - 0.02
    - 0.16
    stair_length: 0.35
surfaces:
  visual:
    grass:
      rgb:
      - 0.28
      - 0.52
      - 0.18
      speck_rgb:
      - 0.16
      - 0.34
      - 0.1
      speck_density: 0.35
      texrepeat: 4.0
      reflectance: 0.0
    snow:
      rgb:
      - 0.93
      - 0.94
      - 0.97
      speck_rgb:
      - 0.8
      - 0.85
      - 0.93
      speck_density: 0.25
      texrepeat: 4.0
      reflectance: 0.0
    gravel:
      rgb:
      - 0.52
      - 0.5
      - 0.47
      speck_rgb:
      - 0.3
      - 0.29
      - 0.27
      speck_density: 0.5
      texrepeat: 4.0
      reflectance: 0.0
    mud:
      rgb:
      - 0.36
      - 0.25
      - 0.15
      speck_rgb:
      - 0.25
      - 0.17
      - 0.1
      speck_density: 0.3
      texrepeat: 4.0
      reflectance: 0.0
    concrete:
      rgb:
      - 0.68
      - 0.68
      - 0.66
      speck_rgb:
      - 0.58
      - 0.58
      - 0.56
      speck_density: 0.15
      texrepeat: 4.0
      reflectance: 0.0
    mulch:
      rgb:
      - 0.45
      - 0.26
      - 0.14
      speck_rgb:
      - 0.62
      - 0.4
      - 0.22
      speck_density: 0.45
      texrepeat: 4.0
      reflectance: 0.0
  physical:
    concrete:
      friction: 0.9
      solref:
      - 0.008
      - 1.0
      solimp:
      - 0.9
      - 0.95
      - 0.001
      - 0.5
      - 2.0
    gravel:
      friction: 0.6
      solref:
      - 0.008
      - 1.0
      solimp:
      - 0.9
      - 0.95
      - 0.001
      - 0.5
      - 2.0
    grass:
      friction: 0.7
      solref:
      - 0.008
      - 1.0
      solimp:
      - 0.9
      - 0.95
      - 0.001
      - 0.5
      - 2.0
    mulch:
      friction: 0.65
      solref:
      - 0.01
      - 1.0
      solimp:
      - 0.9
      - 0.95
      - 0.001
      - 0.5
      - 2.0
    mud:
      friction: 0.45
      solref:
      - 0.01
      - 1.0
      solimp:
      - 0.85
      - 0.95
      - 0.002
      - 0.5
      - 2.0
    snow:
      friction: 0.4
      solref:
      - 0.01
      - 1.0
      solimp:
      - 0.85
      - 0.95
      - 0.002
      - 0.5
      - 2.0
controller:
  _target_: cart.sim.control.trot.TrotController
  period: 0.34
  swing_fraction: 0.5
  swing_height: 0.19
  raibert_gain: 0.15
  max_slope_deg: 25.0
  level_gain: 0.5
  max_step: 0.25
  gravity_ff: true
  velocity_ki: 1.0
  max_velocity_bias: 0.4
  velocity_error_clip: 0.1
  height_damping: 1.5
  tilt_kp: 1.8
  tilt_kd: 0.29
  reach_down_speed: 0.5
  max_reach: 0.1
  contact_force: 1.0
task:
  speed: 0.6
  heading_gain: 1.0
  lateral_gain: 0.5
  goal_margin: 0.5
  fall_tilt_deg: 60.0
  fall_height_fraction: 0.4
  image_height: 72
  image_width: 128
  proprio_window: 20
  scan_rows: 16
  scan_cols: 8
  scan_length: 1.6
  scan_width: 0.8
  scan_behind: 0.2
physics:
  timestep: 0.002
  control_substeps: 10
  integrator: implicitfast
difficulty: 0.3
seed: 0
tss:
  alphas:
  - 0.6
  - 0.8
  - 1.0
  - 1.2
  dhs:
  - -0.04
  - 0.0
  - 0.04
  seq_len: 2
  patterns:
  - constant
  - ramp
  step_at: 1
  decision_dt: 0.4
cost:
  w_dq: 1.0
  w_track: 1.0
  w_effort: 0.2
  tracking: reference
  fall_penalty: 5.0
data:
  root: data
  dir: null
  num_samples: 512
  shard_size: 32
  workers: 2
  seed: 0
  difficulty_range:
  - 0.0
  - 0.6
  max_decisions: 20
  warmup_decisions: 1
  p_best: 0.5
  label_copies: 1
  label_noise_scale: 1.0
  job: 0
  num_jobs: 1
  batch_size: 32
  val_fraction: 0.2
  test_fraction: 0.1
  loader_workers: 0
model:
  fusion:
    _target_: cart.modules.fusion.AttentionFusion
    _partial_: true
    dim: 256
    heads: 4
    out_dim: 256
  _target_: cart.modules.cart_module.CARTModule
  visual:
    _target_: cart.modules.visual.VisualEncoder
    in_channels: ${cart.input_width:visual}
    channels:
    - 32
    - 64
    - 128
    out_dim: 256
  mesh:
    _target_: cart.modules.mesh.MeshEncoder
    in_dim: ${cart.input_width:mesh}
    hidden: 256
    out_dim: 256
  proprio:
    _target_: cart.modules.proprio.ProprioEncoder
    in_dim: ${cart.input_width:proprio}
    hidden: 128
    out_dim: 256
  sequence_encoder:
    _target_: cart.modules.sequence.SequenceEncoder
    _partial_: true
    hidden: 64
    out_dim: 64
  scorer:
    _target_: cart.modules.scorer.Scorer
    _partial_: true
    hidden: 256
  optimizer:
    _target_: torch.optim.Adam
    _partial_: true
    lr: 0.001
    weight_decay: 1.0e-05
  loss:
    kind: listwise
    temperature: 0.5
    margin: 0.1
    standardise: plain
    fall_weight: 0.0
    gain_weight: 0.0
    gain_scale: 0.1
  fall_cost: ${cost.fall_penalty}
  ext_dropout: 0.2
  seed: ${seed}
eval:
  trials: 20
  methods:
  - nominal
  - conservative
  - random
  - oracle
  - cart
  terrains: null
  difficulties: null
  checkpoints:
    blind: null
    vision_only: null
  split: test
  seed_offset: 1000000
  validation_seed_offset: 2000000
  max_decisions: 100
  workers: 2
  conservative_alpha: 0.6
  distance_horizon: 10.0
  bootstrap: 1000
  noise:
    joint_vel: 0.05
    base_rate: 0.01
    base_vel: 0.005
    height: 0.002
    scale: 1.0
    copies: 3
  margin: null
