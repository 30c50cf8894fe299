# The paper's PPO for the dribble: Table 4 with the corrections from the released code
# (docs/training.md): policy and value nets 2 x 64 tanh, separate; a state-independent
# log-std starting at 0; 2048 steps per batch; clip 0.2; entropy 0; 10 epochs of minibatches
# of 64; Adam at 3e-4 (the table's 3x10^6 is a typo); gamma 0.99, lambda 0.95; learning rate
# and clip range annealed linearly to 0; observations normalised by a running mean and std;
# 1.7e6 steps, the curriculum by steps (the learner's spawn scale c = 0.2, 0.6, 1.0, 1.2
# from 0, 300k, 600k and 1M steps; the opponent stands until 1.4M steps, then runs the scripted
# dribbler; the opponent's spawn distance shrinks as the paper says, f = 1.0 to 0.6).
# Departures forced by rsl-rl: the normalised observations are not clipped to +-5, gradients
# are clipped at max_grad_norm (set far above any gradient here: Baselines' ppo1 does not
# clip), and 8 copies collect the batch together (8 x 256 steps), not one simulator.
task: dribble
env: {reward: {variant: paper}}  # equation 12 (the environment's default is "robust")
opponent: curriculum
seed: 0
num_envs: 8
workers: 2
total_steps: 1700000
num_steps_per_env: 256    # 8 x 256 = 2048 steps per batch
save_interval: 10
torch_threads: 1
rsl_rl_console: false
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
  init_std: 1.0           # log-std 0
  std_type: log
critic:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
algorithm:
  learning_rate: 0.0003
  schedule: linear        # learning rate and clip annealed to 0 over total_steps
  num_learning_epochs: 10
  num_mini_batches: 32    # 2048 / 32 = minibatches of 64
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.0
  value_loss_coef: 1.0    # ppo1: policy loss + value loss, unweighted
  use_clipped_value_loss: false
  max_grad_norm: 1000000.0
curriculum:
  mode: steps
  spawn_steps: [300000, 600000, 1000000]
  spawn_scales: [0.2, 0.6, 1.0, 1.2]
  opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
  opponent_steps: [1400000]
  opponent_stages: [frozen, scripted]
