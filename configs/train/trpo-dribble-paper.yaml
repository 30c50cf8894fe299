# The paper's TRPO for the dribble: as configs/train/trpo-racing-paper.yaml (Table 2 with the
# corrections: 2 x 32 tanh nets, 2048 steps per batch, max KL 0.01, 10 CG iterations, damping
# 0.1, gamma 0.99, lambda 0.98, the value function 5 epochs at 1e-3) over 1.7e6 steps, the
# curriculum by steps as the paper's PPO (c = 0.2, 0.6, 1.0, 1.2 from 0, 300k, 600k and 1M
# steps; the opponent stands until 1.4M steps, then runs the scripted dribbler; f = 1.0 to 0.6).
# Departures: 2 copies collect the batch together (2 x 1024 steps), not one simulator.
task: dribble
algo: trpo
env: {reward: {variant: paper}}  # equation 12 (the environment's default is "robust")
opponent: curriculum
seed: 0
num_envs: 2
workers: 2
total_steps: 1700000
num_steps_per_env: 1024
save_interval: 10
torch_threads: 1
actor:
  hidden_dims: [32, 32]
  activation: tanh
  obs_normalization: true
  init_std: 1.0
critic:
  hidden_dims: [32, 32]
  activation: tanh
  obs_normalization: true
trpo:
  learning_rate: 0.001
  batch_size: 64
  n_critic_updates: 5
  target_kl: 0.01
  cg_max_steps: 10
  cg_damping: 0.1
  line_search_shrinking_factor: 0.5
  line_search_max_iter: 10
  gamma: 0.99
  gae_lambda: 0.98
  normalize_advantage: true
  obs_clip: 5.0
curriculum:
  mode: steps
  spawn_steps: [300000, 600000, 1000000]
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_steps: [1400000]
  opponent_stages: [frozen, scripted]
