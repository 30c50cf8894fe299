# The league run of configs/league/train.yaml with its snapshots gated at the league stage: one
# every 400k steps while the curriculum plays the standing and the scripted opponents (the early
# members, the first PPO member among them), then only once the learner beats every member of
# its pool (all earlier snapshots, Frozen and the scripted dribbler) with x >= 0.7, so that every
# league-stage member beats all earlier ones (docs/league.md). At least 20 counted games against
# each, not 50: PFSP's f_hard rarely draws the members the learner already beats (x near 1).
# The default of `soccer-marl league train`; its recorded run: benchmarks/results/league.json.
registry: runs/league.sqlite  # the league registry it plays in (--db); made when missing
name: ""                 # the learner's member name ("": the run folder's name)
league: league/default.yaml   # payoff, matchmaking, ratings, permanent members (LeagueConfig)

snapshots:               # league.train_config.SnapshotConfig
  every_steps: 400000    # a snapshot of the learner joins the league every this many steps ...
  periodic_stages: [frozen, scripted]   # ... before the league stage only ...
  margin: 0.2            # ... or once it beats every member of its pool with x >= 0.5 + margin
  min_games: 20          # (counted games against each of them first)
  latest_every: 5        # iterations between exports of the latest self (the self-play opponent)

suite:                   # league.suite_jobs.SuiteRunConfig: every snapshot plays the opponent
  episodes: 20           # suite, this many episodes per opponent, in a process of its own
  workers: 1             # (docs/league.md)

train: train/ppo-league.yaml   # the PPO learner (soccer_marl.training.config.TrainConfig)
