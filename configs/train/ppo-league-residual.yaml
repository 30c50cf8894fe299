# The PPO learner of the residual league (configs/league/train-residual.yaml and
# train-exploiter.yaml, the two learners of configs/league/population.yaml): the shipped
# dribble's residual learner (configs/train/ppo-dribble.yaml: a correction to the scripted
# dribbler) started from the shipped ppo-dribble itself (init_policy; its critic fresh), in the
# league from the first step at the curriculum's last spawn scales. (The run started from
# zero corrections with a frozen stage first forgot how to dribble past Frozen in the league:
# benchmarks/README.md, "The population run".)
task: dribble
env:
  action_base: scripted
  max_steps: 600
  reward:
    variant: robust
    robust: {fell: -10.0}
opponent: curriculum
init_policy: ppo-dribble
seed: 0
num_envs: 16
workers: 1             # two learners share the machine's two cores
total_steps: 6000000   # 4 hours or less at 420 steps/s or more each
num_steps_per_env: 64
save_interval: 10
torch_threads: 1
collection: overlapped
# init_std: about ppo-dribble's own at the end of its training (0.10, 0.11, 0.05; its export
# does not record it), not a fresh learner's 0.2, which plays it markedly worse
actor: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true, init_std: 0.1,
        std_type: log}
critic: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true}
algorithm:
  learning_rate: 0.0003
  schedule: adaptive
  desired_kl: 0.02
  num_learning_epochs: 5
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  entropy_coef: 0.0
  value_loss_coef: 1.0
  use_clipped_value_loss: true
  max_grad_norm: 1.0
curriculum:
  mode: steps
  spawn_scales: [1.2]            # ppo-dribble's curriculum's last spawn scales ...
  spawn_steps: []
  opponent_spawn_scales: [0.6]
  opponent_stages: [league]      # ... and the league from the start: it starts as ppo-dribble
  opponent_steps: []
  league_match: true
