# A tiny league training run for tests and the docs (seconds): 2 copies in the trainer's
# process, 8 steps each per iteration, 6-step episodes; the curriculum stands for the first
# iteration, plays the scripted dribbler in the second and the league from the third on; a
# snapshot every 2 iterations.
registry: runs/league.sqlite
league: league/default.yaml
snapshots: {every_steps: 32, margin: 0.0, min_games: 1, latest_every: 1}
train:
  task: dribble
  env: {max_steps: 6}
  opponent: curriculum
  num_envs: 2
  workers: 0
  total_steps: 128
  num_steps_per_env: 8
  save_interval: 2
  actor: {hidden_dims: [16, 16]}
  critic: {hidden_dims: [16, 16]}
  algorithm: {num_learning_epochs: 1, num_mini_batches: 2}
  curriculum:
    mode: steps
    spawn_steps: [16, 32, 48]
    opponent_stages: [frozen, scripted, league]
    opponent_steps: [16, 32]
