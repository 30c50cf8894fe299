# PPO for the dribble as a residual learner: the network's action is a correction added to the
# scripted dribbler's request (policies.residual), its output layer starting at zero, so the
# learner starts as the scripted dribbler and learns what it gets wrong (docs/training.md).
# `soccer-marl train dribble` uses it; configs/train/ppo-dribble-scratch.yaml learns from scratch.
task: dribble
env:                      # overrides of configs/env/dribble.yaml
  action_base: scripted   # the residual's base: the hand-coded dribbler
  max_steps: 600          # 60 s training episodes: more starts per step, less standing about
  reward:                 # the environment's default: leaving the area, the ball out, falls,
    variant: robust       # contact and time cost; the approach aimed behind the ball, the
                          # ball's progress toward the line's middle (departures.md) ...
    robust:               # ... with a fall as dear as conceding (the default -3: a residual
      fell: -10.0         # learner that walks faster fell in 6 % of its episodes past frozen)
      correction: -0.03   # and each departure from the base charged: without it the learner's
                          # corrections averaged 0.3 of the forward and 0.57 of the sideways
                          # limit past frozen too, where the scripted dribbler alone wins 99.8 %
opponent: curriculum      # the curriculum's stages: frozen, then the scripted dribbler
seed: 0
num_envs: 32              # copies of the environment ...
workers: 4                # ... over more processes than the 2 cores (as ppo-racing.yaml)
collection: overlapped    # the next rollout runs during PPO's update, one update behind
total_steps: 3500000      # the paper's 1.7M, and 1.8M more: 2.7M or more in the mixture
num_steps_per_env: 64     # 32 x 64 = 2048 steps per iteration, 4 minibatches of 512
save_interval: 10
torch_threads: 1
rsl_rl_console: false
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
  init_std: 0.2           # 0.2 of the limits on top of the base: the scripted dribbler with this
                          # noise still dribbles past frozen (38 of 40), not past the pursuer
  std_type: log
critic:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
algorithm:
  learning_rate: 0.0003
  schedule: adaptive
  desired_kl: 0.02        # the KL spans two updates with one of lag (as ppo-racing.yaml)
  num_learning_epochs: 5
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.0       # the paper's: with 0.005 the policy's std grew from 0.5 to 0.7
  value_loss_coef: 1.0
  use_clipped_value_loss: true
  max_grad_norm: 1.0
curriculum:
  mode: success           # move up a level when the learner dribbles in >= promote_at ...
  promote_at: 0.6
  success_window: 100     # ... of the last 100 episodes on the level
  min_steps_per_level: 50000
  max_steps_per_level: 200000  # ... or after this many steps on it: the mixture comes by 0.8M
                               # at the latest, 2.7M of the budget in it
  spawn_scales: [0.2, 0.6, 1.0, 1.2]            # the learner's spawn scale c per level
  spawn_steps: [300000, 600000, 1000000]        # (steps mode only)
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]  # the opponent's f per level
  opponent_stages: [frozen, mixture]
  opponent_steps: [1400000]                     # (steps mode only)
  mixture:                # the last stage: an opponent drawn per episode, by weight, in matches
    frozen: 2             # a standing opponent: no one breaks a stall but the learner
    scripted: 2           # the hand-coded dribbler: a race to the ball
    blocker: 2            # stands in the ball's way to the line
    pursuer: 4            # goes for the ball and contests it, bodies included: the base's worst
    guard: 2              # waits on the line it defends
    random: 1             # random requests
    self: 1               # the learner itself (a snapshot, refreshed every 10 iterations)
self_snapshot_every: 10
