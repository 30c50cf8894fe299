task: dribble
seed: 1
config:
  task: dribble
  algo: ppo
  env:
    max_steps: 600
    reward: {variant: tuned}
  opponent: curriculum
  seed: 1
  num_envs: 32
  workers: 4
  total_steps: 1700000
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
    num_mini_batches: 4, clip_param: 0.2, gamma: 0.99, lam: 0.95, entropy_coef: 0.005,
    value_loss_coef: 1.0, use_clipped_value_loss: true, max_grad_norm: 1.0, normalize_advantage_per_mini_batch: false}
  curriculum:
    mode: success
    spawn_steps: [300000, 600000, 1000000]
    spawn_scales: [0.2, 0.6, 1.0, 1.2]
    opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
    opponent_steps: [1400000]
    opponent_stages: [frozen, scripted]
    promote_at: 0.6
    min_steps_per_level: 50000
    max_steps_per_level: 200000
    league_match: true
    success_window: 100
command: soccer-marl train dribble --seed 1
git: {commit: 98afc522da8eb69f1a315485542ae6246d8ba24e, dirty: true}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.2.0, numpy: 2.4.6}
iterations: 831
steps: 1701888
wall_seconds: 1850.0
wall_clock: 0:30:50
steps_per_second: 919.9
last_session: {steps: 1701888, wall_seconds: 1850.0, steps_per_second: 919.9, env_step_steps_per_second: 1138.4}
resumes: 0
results: {mean_return: 6.458033654052388, mean_length: 277.06, success_rate: 0.3,
  speed: null, episodes: 100}
curriculum: {steps: 1701888, spawn_level: 3, spawn_scale: 1.2, opponent_spawn_scale: 0.6,
  opponent_stage: scripted, match: false}
checkpoint: model_830.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
