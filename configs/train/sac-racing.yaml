# SAC (stable-baselines3) for racing on a 2-core machine (the paper has no SAC), tuned by a
# search of 200k-step pilots (benchmarks/results/algorithms/search/sac-racing.json: learning
# rate 3e-4|1e-3 x 1|2 gradient steps a vector step; 1e-3 with 1 ranked first, by 1 in 217)
# (soccer_marl.training.config.TrainConfig and SACConfig list every key).
# `soccer-marl train racing --algo sac` uses this file.
task: racing
algo: sac
env: {}
seed: 0
num_envs: 2               # one copy per worker process
workers: 2
total_steps: 300000
num_steps_per_env: 500    # 2 x 500 = 1000 steps per iteration (progress line, save_interval)
save_interval: 10         # a checkpoint (and the replay buffer) every 10k steps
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
  learning_rate: 0.001         # every net's Adam (the starting point: 3e-4)
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  buffer_size: 300000
  learning_starts: 2000         # steps of uniform random actions first
  train_freq: 1                 # every vector step (2 transitions) ...
  gradient_steps: 1             # ... one update
  ent_coef: auto                # the entropy coefficient learnt towards ...
  target_entropy: auto          # ... minus the action count
  obs_clip: 5.0
