task: dribble
seed: 1
config:
  task: dribble
  algo: ppo
  env:
    action_base: scripted
    max_steps: 600
    reward:
      variant: robust
      robust: {fell: -10.0, correction: -0.03}
  opponent: curriculum
  seed: 1
  num_envs: 32
  workers: 4
  total_steps: 3500000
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
    spawn_steps: [300000, 600000, 1000000]
    spawn_scales: [0.2, 0.6, 1.0, 1.2]
    opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
    opponent_steps: [1400000]
    opponent_stages: [frozen, mixture]
    promote_at: 0.6
    min_steps_per_level: 50000
    max_steps_per_level: 200000
    league_match: true
    mixture: {frozen: 2, scripted: 2, blocker: 2, pursuer: 4, guard: 2, random: 1,
      self: 1}
    success_window: 100
command: soccer-marl train dribble --seed 1 --out runs/train/corr-seed1 --no-progress
git: {commit: 4fef131c4356928c47720940d51f3636e6532dcd, dirty: false}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.2.0, numpy: 2.4.6}
iterations: 1709
steps: 3500032
wall_seconds: 3099.2
wall_clock: 0:51:39
steps_per_second: 1129.4
last_session: {steps: 3500032, wall_seconds: 3099.2, steps_per_second: 1129.4, env_step_steps_per_second: 1558.9}
resumes: 0
results: {mean_return: 22.11845347299495, mean_length: 123.61, success_rate: 0.85,
  speed: null, episodes: 100}
curriculum: {steps: 3500032, spawn_level: 3, spawn_scale: 1.0, opponent_spawn_scale: 1.0,
  opponent_stage: mixture, match: true}
checkpoint: model_1708.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
