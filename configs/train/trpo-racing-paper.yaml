# The paper's TRPO for racing (Table 2 with the released code's corrections, OpenAI Baselines'
# trpo_mpi): policy and value nets 2 x 32 tanh, separate; a state-independent log-std starting
# at 0; 2048 steps per batch (the paper prints 1024); max KL 0.01; 10 conjugate-gradient
# iterations with damping 0.1; gamma 0.99, lambda 0.98; the value function 5 epochs of Adam at
# 1e-3 in minibatches of 64; a line search halving the step up to 10 times; advantages
# normalised; observations normalised by a running mean and std clipped to +-5; 1e6 steps.
# Departures: 2 copies collect the batch together (2 x 1024 steps), not one simulator.
task: racing
algo: trpo
env: {}
seed: 0
num_envs: 2
workers: 2
total_steps: 1000000
num_steps_per_env: 1024   # 2 x 1024 = 2048 steps per batch
save_interval: 10
torch_threads: 1
actor:
  hidden_dims: [32, 32]
  activation: tanh
  obs_normalization: true
  init_std: 1.0           # log-std 0
critic:
  hidden_dims: [32, 32]
  activation: tanh
  obs_normalization: true
trpo:
  learning_rate: 0.001    # the value function's Adam
  batch_size: 64          # its minibatch
  n_critic_updates: 5     # its epochs per batch
  target_kl: 0.01         # max KL
  cg_max_steps: 10
  cg_damping: 0.1
  line_search_shrinking_factor: 0.5
  line_search_max_iter: 10
  gamma: 0.99
  gae_lambda: 0.98
  normalize_advantage: true
  obs_clip: 5.0
