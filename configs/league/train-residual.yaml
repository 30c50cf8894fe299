# The main agent of configs/league/population.yaml: the residual learner
# (train/ppo-league-residual.yaml) in the residual league (league/residual.yaml: the suite's
# opponents and ppo-dribble permanent). A snapshot joins once it beats every member of its pool
# (the permanent ones, every snapshot, the exploiters' included) with x >= 0.6 after 30 counted
# games against each, or every 1.5M steps when none has (the lineage goes on; such a snapshot
# is not counted as a generation through the gate).
registry: runs/league/population.sqlite
name: ""
league: league/residual.yaml
role: main

snapshots:
  every_steps: 1500000
  margin: 0.1
  min_games: 30
  latest_every: 5

suite: {episodes: 20, workers: 1}   # each snapshot on the opponent suite, in the background

train: train/ppo-league-residual.yaml
