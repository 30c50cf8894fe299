# ppo-game-v5.yaml with the striker as the residual's base instead of the scripted player, the
# one change: v5's seed 0 met the unguarded goal (85.5 %) and missed the keeper (65.5 %, aim
# 70 %), and over five configs no seed met both. The scripted player dribbles at the goal's
# middle, into the keeper (45.5 % goals against it); the striker aims past it at the open side
# of the mouth (62.5 %; benchmarks/README.md, "Learned soccer").
task: game
env:                      # overrides of configs/env/game.yaml
  action_base: striker     # the scripted player aiming past a keeper (policies.md)
  reward:
    variant: robust
    robust: {fell: -10.0, correction: -0.03}  # ... and each departure from the base charged
opponent: curriculum      # an unguarded goal (frozen, near the centre spot), then the mixture
seed: 0
num_envs: 32
workers: 4
collection: overlapped
total_steps: 5000000
num_steps_per_env: 64
save_interval: 10
torch_threads: 1
rsl_rl_console: false
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
  init_std: 0.2           # on the walk, the kick value and the direction; the correction moves
  std_type: log           # the kick value by twice its own, so a base's "no kick" (-1) stays
                          # 2.5 standard deviations below the threshold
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
  mode: success           # on to the mixture when the learner scores in >= promote_at ...
  promote_at: 0.6
  success_window: 100     # ... of the last 100 games on the level
  min_steps_per_level: 50000
  max_steps_per_level: 300000
  spawn_scales: [1.0]     # the game's own spawns from the start: the base already scores
  spawn_steps: []
  opponent_spawn_scales: [1.0]
  opponent_stages: [frozen, mixture]
  opponent_steps: [300000]                      # (steps mode only)
  mixture:                # the last stage: an opponent drawn per game, by weight
    frozen: 3             # a robot standing near the centre spot: the goal unguarded
    keeper: 3             # a frozen keeper: walks into its goal's mouth and stands
    scripted-player: 3    # the hand-coded player: the aim's opponent
    self: 1               # the learner itself (a snapshot, refreshed every 10 iterations)
self_snapshot_every: 10
