task: racing
seed: 1
config:
  task: racing
  env: {}
  opponent: curriculum
  seed: 1
  num_envs: 8
  workers: 2
  total_steps: 300000
  num_steps_per_env: 64
  save_interval: 10
  torch_threads: 1
  rsl_rl_console: false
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
  algorithm: {learning_rate: 0.0003, schedule: adaptive, desired_kl: 0.01, num_learning_epochs: 5,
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
    success_window: 100
command: soccer-marl train racing --seed 1 --out runs/train/ppo-racing-seed1
git: {commit: df4a2d82114f9c9e34c42926455b5ed61e748e43, dirty: false}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.0.1, numpy: 2.4.6}
iterations: 586
steps: 300032
wall_seconds: 350.7
wall_clock: 0:05:50
steps_per_second: 855.5
last_session: {steps: 300032, wall_seconds: 350.7, steps_per_second: 855.5, env_step_steps_per_second: 1083.2}
resumes: 0
results: {mean_return: 218.87729568810457, mean_length: 241.54, success_rate: 1.0,
  speed: 0.7452430454075478, episodes: 100}
curriculum: null
checkpoint: model_585.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
