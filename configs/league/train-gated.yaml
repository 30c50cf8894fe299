# The league run of configs/league/train.yaml with its snapshots gated at the league stage: one
# every 400k steps while the curriculum plays the standing and the scripted opponents (the early
# members, the first PPO member among them), then only once the learner beats every member of
# its pool (all earlier snapshots, Frozen and the scripted dribbler) with x >= 0.7, so that every
# league-stage member beats all earlier ones (docs/league.md). At least 20 counted games against
# each, not 50: PFSP's f_hard rarely draws the members the learner already beats (x near 1).
registry: runs/league.sqlite  # the league registry it plays in (--db); made when missing
name: ""                 # the learner's member name ("": the run folder's name)
league: league/default.yaml   # payoff, matchmaking, ratings, permanent members (LeagueConfig)

snapshots:               # league.train_config.SnapshotConfig
  every_steps: 400000    # a snapshot of the learner joins the league every this many steps ...
  periodic_stages: [frozen, scripted]   # ... before the league stage only ...
  margin: 0.2            # ... or once it beats every member of its pool with x >= 0.5 + margin
  min_games: 20          # (counted games against each of them first)
  latest_every: 5        # iterations between exports of the latest self (the self-play opponent)

train:                   # soccer_marl.training.config.TrainConfig (configs/train/ppo-dribble.yaml)
  task: dribble
  env:
    max_steps: 600
    reward: {variant: tuned}
  opponent: curriculum
  seed: 0
  num_envs: 16
  workers: 2
  total_steps: 4400000   # 70 minutes or more on two cores (860-1,300 steps/s)
  num_steps_per_env: 64
  save_interval: 10
  torch_threads: 1
  actor: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true, init_std: 0.5,
          std_type: log}
  critic: {hidden_dims: [64, 64], activation: tanh, obs_normalization: true}
  algorithm:
    learning_rate: 0.0003
    schedule: adaptive
    desired_kl: 0.01
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    entropy_coef: 0.005
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    max_grad_norm: 1.0
  curriculum:
    mode: steps          # the dribble's schedule (configs/train/ppo-dribble.yaml), then the league:
    promote_at: 0.6
    success_window: 100
    min_steps_per_level: 50000
    max_steps_per_level: 200000  # (success mode only)
    spawn_scales: [0.2, 0.6, 1.0, 1.2]
    spawn_steps: [300000, 600000, 1000000]
    opponent_spawn_scales: [1.0, 0.85, 0.7, 0.6]
    opponent_stages: [frozen, scripted, league]
    opponent_steps: [800000, 1700000]   # scripted from 0.8M, the league from 1.7M
    league_match: true   # league games as matches (false: the drills' spawns, respawns)
