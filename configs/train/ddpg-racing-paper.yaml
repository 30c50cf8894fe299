# The paper's DDPG for racing (Table 3 with the released code's corrections, OpenAI Baselines'
# ddpg): actor and critic 64-64 ReLU with layer norm; Adam at 1e-4 (actor) and 1e-3 (critic);
# critic L2 1e-2 on its hidden-layer weights; minibatches of 64; gamma 0.99; tau 0.01; a replay
# buffer of 1e6; cycles of 100 steps then 50 updates, from the first step; observations
# normalised by a running mean and std clipped to +-5; 1e6 steps.
# Departures: the original explores with adaptive parameter-space noise (0.2, the desired
# action-space std). Stable-Baselines3 has no parameter noise, so this uses its closest honest
# equivalent, Gaussian action noise of std 0.2 on the actions in [-1, 1]. SB3's critic takes
# the action at its input (Baselines' at its second layer).
task: racing
algo: ddpg
env: {}
seed: 0
num_envs: 1               # one simulator, as the original
workers: 0                # stepped in the trainer's process
total_steps: 1000000
num_steps_per_env: 1000   # an iteration (progress line, save_interval) of 1000 steps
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
  learning_rate: 0.0001         # the actor's Adam
  critic_learning_rate: 0.001
  critic_l2: 0.01
  layer_norm: true
  batch_size: 64
  gamma: 0.99
  tau: 0.01
  buffer_size: 1000000
  learning_starts: 0            # the noisy policy from the first step, no random warm-up
  train_freq: 100               # 100 steps ...
  gradient_steps: 50            # ... then 50 updates
  noise: normal                 # not parameter noise: SB3 has none (see above)
  noise_std: 0.2
  obs_clip: 5.0
