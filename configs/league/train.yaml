# soccer-marl league train (league.train_config.LeagueTrainConfig): a PPO learner that trains the
# dribble against the curriculum's stages, standing, then the scripted dribbler, then opponents
# drawn from the league registry by matchmaking; its snapshots join the league. docs/league.md.
# Snapshots every 400k steps throughout (its recorded run: benchmarks/results/
# league-periodic.json); the default, train-gated.yaml, gates them by a margin in the league.
registry: runs/league.sqlite  # the league registry it plays in (--db); made when missing
name: ""                 # the learner's member name ("": the run folder's name)
league: league/default.yaml   # payoff, matchmaking, ratings, permanent members (LeagueConfig)

snapshots:               # league.train_config.SnapshotConfig
  every_steps: 400000    # a snapshot of the learner joins the league every this many steps ...
  margin: 0.2            # ... or once it beats every member of its pool with x >= 0.5 + margin
  min_games: 50          # (counted games against each of them first)
  latest_every: 5        # iterations between exports of the latest self (the self-play opponent)

suite:                   # league.suite_jobs.SuiteRunConfig: every snapshot plays the opponent
  episodes: 20           # suite, this many episodes per opponent, in a process of its own
  workers: 1             # (docs/league.md)

train: train/ppo-league.yaml   # the PPO learner (soccer_marl.training.config.TrainConfig)
