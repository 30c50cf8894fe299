# DDPG (stable-baselines3) for racing on a 2-core machine, from the paper's nets, tuned by a
# search of 200k-step pilots (benchmarks/results/algorithms/search/ddpg-racing.json: action
# noise 0.1|0.3 x the actor's learning rate 1e-4|1e-3; noise 0.1 with 1e-3 ranked first)
# (soccer_marl.training.config.TrainConfig and DDPGConfig list every key).
# Exploration is Gaussian action noise: SB3 has no parameter-space noise (the original's).
# `soccer-marl train racing --algo ddpg` uses this file.
task: racing
algo: ddpg
env: {}
seed: 0
num_envs: 2               # one copy per worker process
workers: 2
total_steps: 300000
num_steps_per_env: 500    # 2 x 500 = 1000 steps per iteration (progress line, save_interval)
save_interval: 10         # a checkpoint (and the replay buffer) every 10k steps
torch_threads: 1
actor:
  hidden_dims: [64, 64]
  activation: relu
  obs_normalization: true
critic:
  hidden_dims: [64, 64]
  activation: relu
  obs_normalization: true
ddpg:
  learning_rate: 0.001          # the actor's Adam (the starting point: 1e-4)
  critic_learning_rate: 0.001
  critic_l2: 0.0
  layer_norm: true
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  buffer_size: 300000
  learning_starts: 2000         # steps of uniform random actions first
  train_freq: 1                 # every vector step (2 transitions) ...
  gradient_steps: 1             # ... one update
  noise: normal
  noise_std: 0.1               # (the starting point: 0.2)
  obs_clip: 5.0
