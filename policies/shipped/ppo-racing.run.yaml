task: racing
seed: 0
config:
  task: racing
  algo: ppo
  env: {}
  opponent: curriculum
  seed: 0
  num_envs: 32
  workers: 4
  total_steps: 600000
  num_steps_per_env: 64
  save_interval: 10
  torch_threads: 1
  rsl_rl_console: false
  collection: overlapped
  fused_optimizer: false
  actor:
    hidden_dims: [64, 64]
    activation: tanh
    obs_normalization: true
    init_std: 0.5
    std_type: log
  critic:
    hidden_dims: [64, 64]
    activation: tanh
    obs_normalization: true
    init_std: 1.0
    std_type: log
  algorithm: {learning_rate: 0.0003, schedule: adaptive, desired_kl: 0.02, num_learning_epochs: 5,
    num_mini_batches: 4, clip_param: 0.2, gamma: 0.99, lam: 0.95, entropy_coef: 0.002,
    value_loss_coef: 1.0, use_clipped_value_loss: true, max_grad_norm: 1.0, normalize_advantage_per_mini_batch: false}
  curriculum:
    mode: steps
    spawn_steps: [300000, 600000, 1000000]
    spawn_scales: [0.2, 0.6, 1.0, 1.2]
    opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
    opponent_steps: [1400000]
    opponent_stages: [frozen, scripted]
    promote_at: 0.6
    min_steps_per_level: 0
    max_steps_per_level: 0
    league_match: true
    success_window: 100
command: soccer-marl train racing --seed 0 --out runs/train/ppo-racing-seed0
git: {commit: ec3a5c0d9cb1dc49fd5c130886e4d4ab05780f44, dirty: false}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.2.0, numpy: 2.4.6}
iterations: 293
steps: 600064
wall_seconds: 306.8
wall_clock: 0:05:06
steps_per_second: 1955.7
last_session: {steps: 600064, wall_seconds: 306.8, steps_per_second: 1955.7, env_step_steps_per_second: 2943.8}
resumes: 0
results: {mean_return: 219.14098402193966, mean_length: 239.28, success_rate: 1.0,
  speed: 0.7522825628388696, episodes: 100}
curriculum: null
checkpoint: model_292.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
