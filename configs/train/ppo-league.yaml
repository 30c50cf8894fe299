# The PPO learner of the league runs (configs/league/train.yaml, train-gated.yaml): the dribble
# against the curriculum's stages, standing, then the scripted dribbler, then the league
# (soccer_marl.training.config.TrainConfig; configs/train/ppo-dribble.yaml's nets and PPO).
task: dribble
env:
  max_steps: 600
  reward: {variant: tuned}
opponent: curriculum
seed: 0
num_envs: 16
workers: 2
total_steps: 4400000   # 70 minutes or more on two cores (860-1,300 steps/s)
num_steps_per_env: 64
save_interval: 10
torch_threads: 1
actor: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true, init_std: 0.5,
        std_type: log}
critic: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true}
algorithm:
  learning_rate: 0.0003
  schedule: adaptive
  desired_kl: 0.01
  num_learning_epochs: 5
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.005
  value_loss_coef: 1.0
  use_clipped_value_loss: true
  max_grad_norm: 1.0
curriculum:
  mode: steps          # the dribble's schedule (configs/train/ppo-dribble.yaml), then the league:
  promote_at: 0.6
  success_window: 100
  min_steps_per_level: 50000
  max_steps_per_level: 200000  # (success mode only)
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  spawn_steps: [300000, 600000, 1000000]
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_stages: [frozen, scripted, league]
  opponent_steps: [800000, 1700000]   # scripted from 0.8M, the league from 1.7M
  league_match: true   # league games as matches (false: the drills' spawns, respawns)
