robot:
  body_length: 0.11
  body_width: 0.07
  body_height: 0.035
  body_density: 408.0
  leg_length: 0.05
  leg_radius: 0.005
  leg_density: 1240.0
  edge_offset: 0.01
  servo: hobby
  servo_max_torque: 0.176
  servo_max_velocity: 10.47
  servo_lag: 0.01
  servo_deadband: 0.0079
  servo_frame_period_us: 20000
  joint_lower: -1.5707963267948966
  joint_upper: 1.5707963267948966
cpg:
  f: 4.0
  R: 0.4
  X: 0.04
  a_r: 20.0
  a_x: 20.0
  mu: 20.0
  dt: ${sim.dt}
sim:
  dt: 0.004166666666666667
  substeps: 5
  solver_iterations: 50
  gravity: -9.81
  lateral_friction: 0.5
  spinning_friction: 0.0
  rolling_friction: 0.0
  restitution: 0.0
  contact_erp: 0.2
  global_cfm: 0.0
  linear_damping: 0.0
  angular_damping: 0.0
  position_gain: 0.3
  velocity_gain: 1.0
  alpha1: 0.001
  alpha2: 0.05
  alive_bonus: 0.05
  max_tilt: 1.0
  min_height: 0.02
  settle_steps: 24
  spawn_clearance: 0.002
env:
  kind: cpg
  max_episode_steps: null
morphology:
  body_width: 1.0
  body_length: 1.0
  front_leg_length: 1.0
  front_leg_radius: 1.0
  hind_leg_length: 1.0
  hind_leg_radius: 1.0
  bounds:
    body_width:
    - 0.8
    - 1.2
    body_length:
    - 0.8
    - 1.2
    front_leg_length:
    - 0.8
    - 1.2
    front_leg_radius:
    - 0.8
    - 1.2
    hind_leg_length:
    - 0.8
    - 1.2
    hind_leg_radius:
    - 0.8
    - 1.2
agent:
  name: dual_sac
  learning_rate: 0.0003
  buffer_size: 100000
  learning_starts: 200
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  target_update_interval: 1
  ent_coef: '0.01'
  net_arch:
  - 256
  - 256
  xi_features: null
  device: auto
  mask_position: true
  warmup_hold: 10
  phase_range: 1.5
  relative_phases: false
  decision_steps: 1
  pop_buffer_size: 1000000
  ind_pop_fraction: 0.0
optimizer:
  name: coadapt
  particles: 50
  generations: 20
  w: 0.7298
  c1: 1.49618
  c2: 1.49618
  velocity_clamp: 0.5
  start_states: 32
logger:
  kind: none
  project: cpgquad
  entity: null
  group: null
  mode: null
seed: 4
iterations: 10
initial_morphologies:
- - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
  - 1.0
- - 1.0
  - 1.0
  - 0.9
  - 1.0
  - 1.1
  - 1.0
- - 1.0
  - 1.0
  - 1.1
  - 1.0
  - 0.9
  - 1.0
- - 0.9
  - 0.9
  - 1.0
  - 1.1
  - 1.0
  - 1.1
- - 1.1
  - 1.1
  - 1.0
  - 0.9
  - 1.0
  - 0.9
training:
  steps_per_morphology: 1000
  initial_steps_per_morphology: null
  episode_steps: 80
  progress_bar: false
evaluation:
  horizon: 40
  discount: 0.99
  workers: 1
  gait_steps: 20
  gait_rollout_steps: 100
  probe_every: 250
  validation_seeds: 3
torch_threads: 1
trust: false
resume: null
