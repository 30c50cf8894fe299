# TRPO (sb3-contrib) for the dribble on a 2-core machine, with the curriculum: a starting point,
# not searched (the environment as configs/train/ppo-dribble.yaml, the curriculum too but with
# 250k steps at most a level; two seeds at 1.7M steps: docs/algorithms.md, the paper's point 5).
# `soccer-marl train dribble --algo trpo` uses this file.
task: dribble
algo: trpo
env:                      # overrides of configs/env/dribble.yaml
  max_steps: 600          # 60 s training episodes: more starts per step, less standing about
  reward: {variant: tuned}  # equation 12 without the proximity bonus, which PPO farms
opponent: curriculum      # the curriculum's stages: frozen, then the scripted dribbler
seed: 0
num_envs: 2               # one copy per worker process
workers: 2
total_steps: 1500000      # the paper's budget is 1.7M
num_steps_per_env: 1024   # 2 x 1024 = 2048 steps per batch
save_interval: 10
torch_threads: 1
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
  init_std: 0.5
critic:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
trpo:
  learning_rate: 0.001
  batch_size: 128
  n_critic_updates: 5
  target_kl: 0.01
  cg_max_steps: 10
  cg_damping: 0.1
  gamma: 0.99
  gae_lambda: 0.95
  obs_clip: 5.0
curriculum:
  mode: success           # up a level at >= 60 % dribbles over the last 100 episodes ...
  promote_at: 0.6
  success_window: 100
  min_steps_per_level: 50000
  max_steps_per_level: 250000  # ... or after this many steps on it
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  spawn_steps: [300000, 600000, 1000000]        # (steps mode only)
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_stages: [frozen, scripted]
  opponent_steps: [1400000]                     # (steps mode only)
