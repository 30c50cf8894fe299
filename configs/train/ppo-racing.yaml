# PPO for racing on a 2-core machine: a tuned guess (soccer_marl.training.config.TrainConfig;
# every key is listed there with its meaning). `soccer-marl train racing` uses this file.
task: racing
env: {}                   # overrides of configs/env/racing.yaml (the paper's reward, 10 Hz)
seed: 0
num_envs: 32              # copies of the environment ...
workers: 4                # ... split over this many processes: more than the 2 cores, so
                          # that a worker done early hands its core to one still stepping
collection: overlapped    # the next rollout runs during PPO's update, one update behind
total_steps: 600000       # policy steps in all (the paper: 1e6; 300k, 146 updates of 2048 steps,
                          # left a pilot seed 0.66 m off the line)
num_steps_per_env: 64     # 32 x 64 = 2048 steps per iteration
save_interval: 10         # iterations between checkpoints
torch_threads: 1          # the learner's torch threads: the workers have the cores
rsl_rl_console: false     # true: rsl-rl's own block per iteration as well
actor:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
  init_std: 0.5           # actions are fractions of the limits: a std of 1 is mostly clipped
  std_type: log
critic:
  hidden_dims: [64, 64]
  activation: tanh
  obs_normalization: true
algorithm:
  learning_rate: 0.0003
  schedule: adaptive      # rsl-rl's KL-adaptive learning rate
  desired_kl: 0.02        # with one update of lag, the KL from the policy that sampled the
                          # rollout spans two updates: twice the 0.01 of on-policy PPO
  num_learning_epochs: 5
  num_mini_batches: 4     # 512 steps each: an update costs per minibatch, hardly per
                          # sample, and its CPU is taken from the workers' cores
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.002
  value_loss_coef: 1.0
  use_clipped_value_loss: true
  max_grad_norm: 1.0
