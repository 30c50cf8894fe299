# The paper's DDPG for the dribble: as configs/train/ddpg-racing-paper.yaml (Table 3 with the
# corrections: 64-64 ReLU actor and critic with layer norm, Adam 1e-4 / 1e-3, critic L2 1e-2,
# batch 64, gamma 0.99, tau 0.01, replay 1e6) over 1.7e6 steps, the curriculum by steps as the
# paper's PPO (c = 0.2, 0.6, 1.0, 1.2 from 0, 300k, 600k and 1M steps; the opponent stands until
# 1.4M steps, then runs the scripted dribbler; f = 1.0 to 0.6).
# Departures: Gaussian action noise of std 0.2 instead of the adaptive parameter noise of 0.2
# (Stable-Baselines3 has no parameter noise); the critic takes the action at its input.
task: dribble
algo: ddpg
env: {reward: {variant: paper}}  # equation 12 (the environment's default is "robust")
opponent: curriculum
seed: 0
num_envs: 1
workers: 0
total_steps: 1700000
num_steps_per_env: 1000
save_interval: 10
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
  learning_rate: 0.0001
  critic_learning_rate: 0.001
  critic_l2: 0.01
  layer_norm: true
  batch_size: 64
  gamma: 0.99
  tau: 0.01
  buffer_size: 1000000
  learning_starts: 0
  train_freq: 100
  gradient_steps: 50
  noise: normal                 # not parameter noise: SB3 has none (see above)
  noise_std: 0.2
  obs_clip: 5.0
curriculum:
  mode: steps
  spawn_steps: [300000, 600000, 1000000]
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_steps: [1400000]
  opponent_stages: [frozen, scripted]
