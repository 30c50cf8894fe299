task: dribble
seed: 0
config:
  task: dribble
  algo: ppo
  env:
    action_base: scripted
    max_steps: 600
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
command: soccer-marl train dribble --config /work/res/configs/train/ppo-dribble-residual.yaml
  --seed 0 --out /work/main/runs/train/residual2-seed0 --no-progress
git: {commit: 9759d9f66224d5845d7e8e277cab68559b9eec2f, dirty: false}
versions: {rsl-rl-lib: 6.1.0, torch: 2.13.0+cpu, mujoco: 4.2.0, numpy: 2.4.6}
iterations: 1465
steps: 3000320
wall_seconds: 1809.7
wall_clock: 0:30:09
steps_per_second: 1657.9
last_session: {steps: 3000320, wall_seconds: 1809.7, steps_per_second: 1657.9, env_step_steps_per_second: 2240.1}
resumes: 0
results: {mean_return: 20.60923524064779, mean_length: 128.04, success_rate: 0.82,
  speed: null, episodes: 100}
curriculum: {steps: 3000320, spawn_level: 3, spawn_scale: 1.0, opponent_spawn_scale: 1.0,
  opponent_stage: mixture, match: true}
checkpoint: model_1464.pt
exports: {torchscript: policy.pt, onnx: policy.onnx}
