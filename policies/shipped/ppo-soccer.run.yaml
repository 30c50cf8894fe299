task: game
seed: 0
config:
  task: game
  algo: ppo
  env:
    action_base: scripted-player
    reward:
      variant: robust
      robust: {fell: -10.0}
  opponent: curriculum
  seed: 0
  num_envs: 32
  workers: 4
  total_steps: 3000000
  num_steps_per_env: 64
  save_interval: 10
  torch_threads: 1
  rsl_rl_console: false
  collection: overlapped
  fused_optimizer: false
  self_snapshot_every: 10
  both_seats: 0
  init_policy: null
  actor:
    hidden_dims: [64, 64]
    activation: tanh
    obs_normalization: true
    init_std: 0.2
    std_type: log
  critic:
    hidden_dims: [64, 64]
    activation: tanh
    obs_normalization: true
    init_std: 1.0
    std_type: log
  algorithm: {learning_rate: 0.0003, schedule: adaptive, desired_kl: 0.02, num_learning_epochs: 5,
    num_mini_batches: 4, clip_param: 0.2, gamma: 0.99, lam: 0.95, entropy_coef: 0.0,
    value_loss_coef: 1.0, use_clipped_value_loss: true, max_grad_norm: 1.0, normalize_advantage_per_mini_batch: false}
  curriculum:
    mode: success
    spawn_steps: []
    spawn_scales: [1.0]
    opponent_spawn_scales: [1.0]
    opponent_steps: [300000]
    opponent_stages: [frozen, mixture]
    promote_at: 0.6
    min_steps_per_level: 50000
    max_steps_per_level: 300000
    league_match: true
    mixture: {frozen: 1, keeper: 2, scripted-player: 4, self: 1}
    success_window: 100
command: soccer-marl train game --seed 0 --out /work/main/runs/train/ppo-game-seed0
  --no-progress
git: {commit: 535958665de54ca9cee4c2ac09909583967f10f2, dirty: false}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.2.0, numpy: 2.4.6}
iterations: 1465
steps: 3000320
wall_seconds: 1673.6
wall_clock: 0:27:53
steps_per_second: 1792.7
last_session: {steps: 3000320, wall_seconds: 1673.6, steps_per_second: 1792.7, env_step_steps_per_second: 2359.9}
resumes: 0
results: {mean_return: 7.80685151379981, mean_length: 354.5, success_rate: 0.55, speed: null,
  episodes: 100}
curriculum: {steps: 3000320, spawn_level: 0, spawn_scale: 1.0, opponent_spawn_scale: 1.0,
  opponent_stage: mixture, match: true}
checkpoint: model_1464.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
