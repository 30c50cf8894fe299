# SAC (stable-baselines3) for the dribble on a 2-core machine, with the curriculum: a tuned
# guess, not searched (the environment and curriculum as configs/train/ppo-dribble.yaml).
# 4 copies, not racing's 2, at one update per vector step: half racing's updates per
# transition, so that the 1.7M-step run fits one 3-hour session on 2 cores (SB3's update is the
# cost: with 2 copies SAC ran at about 115 and DDPG at about 170 steps/s, 4-4.5 and 3 hours);
# SAC's racing search ranked 1 update per vector step above 2, the same direction.
# `soccer-marl train dribble --algo sac` uses this file.
task: dribble
algo: sac
env:
  max_steps: 600
  reward: {variant: tuned}
opponent: curriculum
seed: 0
num_envs: 4               # one copy per worker process (SB3's SubprocVecEnv) ...
workers: 4
total_steps: 1500000
num_steps_per_env: 500
save_interval: 10
torch_threads: 1
actor:
  hidden_dims: [128, 128]
  activation: relu
  obs_normalization: true
critic:
  hidden_dims: [128, 128]
  activation: relu
  obs_normalization: true
sac:
  learning_rate: 0.0003
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  buffer_size: 500000
  learning_starts: 2000
  train_freq: 1             # ... and one update per vector step: one per 4 transitions
  gradient_steps: 1
  ent_coef: auto
  target_entropy: auto
  obs_clip: 5.0
curriculum:
  mode: success
  promote_at: 0.6
  success_window: 100
  min_steps_per_level: 50000
  max_steps_per_level: 250000
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  spawn_steps: [300000, 600000, 1000000]
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_stages: [frozen, scripted]
  opponent_steps: [1400000]
