# ppo-game.yaml with the mixture weighted toward the goals the learner must score on alone: its
# first run (benchmarks/README.md, "Learned soccer") beat the scripted player 323 goals to 2 in
# 500 games but scored on an unguarded goal in 71.5 % of its games (aim 80 %; the scripted player
# 88.5 %) and past the frozen keeper in 60 % (aim 70 %), having met them in 1 and 2 of 8 draws.
# Here: frozen 3, keeper 3, scripted player 3, self 1, and 4M steps instead of 3M.
task: game
env:
  action_base: scripted-player
  reward:
    variant: robust
    robust: {fell: -10.0}
opponent: curriculum
seed: 0
num_envs: 32
workers: 4
collection: overlapped
total_steps: 4000000
num_steps_per_env: 64
save_interval: 10
torch_threads: 1
rsl_rl_console: false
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
algorithm:
  learning_rate: 0.0003
  schedule: adaptive
  desired_kl: 0.02
  num_learning_epochs: 5
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.0
  value_loss_coef: 1.0
  use_clipped_value_loss: true
  max_grad_norm: 1.0
curriculum:
  mode: success
  promote_at: 0.6
  success_window: 100
  min_steps_per_level: 50000
  max_steps_per_level: 300000
  spawn_scales: [1.0]
  spawn_steps: []
  opponent_spawn_scales: [1.0]
  opponent_stages: [frozen, mixture]
  opponent_steps: [300000]
  mixture:
    frozen: 3
    keeper: 3
    scripted-player: 3
    self: 1
self_snapshot_every: 10
