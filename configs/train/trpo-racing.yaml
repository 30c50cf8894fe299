# TRPO (sb3-contrib) for racing on a 2-core machine, tuned by a search of 200k-step pilots
# (benchmarks/results/algorithms/search/trpo-racing.json: target_kl 0.01|0.03 x 512|1024
# steps per copy; 2 x 1024 ranked first, by a hair, and kept the line best)
# (soccer_marl.training.config.TrainConfig and TRPOConfig list every key with its meaning).
# `soccer-marl train racing --algo trpo` uses this file.
task: racing
algo: trpo
env: {}                   # overrides of configs/env/racing.yaml
seed: 0
num_envs: 2               # copies, one per worker process (SB3's SubprocVecEnv) ...
workers: 2                # ... or 0: all in the trainer's process
total_steps: 300000
num_steps_per_env: 1024   # 2 x 1024 = 2048 steps per batch (the starting point: 512)
save_interval: 10         # iterations between checkpoints
torch_threads: 1
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true # SB3's VecNormalize: both nets see the normalised observations
  init_std: 0.5           # actions are fractions of the limits: a std of 1 is mostly clipped
critic:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
trpo:
  learning_rate: 0.001    # the value function's Adam
  batch_size: 128         # the value function's minibatch
  n_critic_updates: 5     # value-function epochs per batch
  target_kl: 0.01         # the KL bound of each policy step
  cg_max_steps: 10
  cg_damping: 0.1
  gamma: 0.99
  gae_lambda: 0.95
  obs_clip: 5.0
