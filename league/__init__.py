"""League self-play: the tournament runner and its episode database (locally or on Ray), the
league registry with its payoff table, matchmaking and ratings, and the league trainer.

* ``league.episodes``: one head-to-head dribble episode (``EpisodeSpec``, ``EpisodeResult``,
  ``EpisodeRunner``);
* ``league.tournament``: matches and round robins, balanced and in parallel (``run``,
  ``TournamentConfig``);
* ``league.stats``: the paper's metric M, Wilson's interval, Table 5 and the crosstable;
* ``league.db``: the SQLite episode database (``EpisodeDB``);
* ``league.replay``: replay (and record) a stored episode, or replay it in the browser;
* ``league.watch``: live matches in the browser (``soccer-marl watch``, on
  ``soccer_marl.web``);
* ``league.registry``: the league registry (``Registry``): members, matches, rating history,
  safe for several processes at once;
* ``league.tournament_import``: a tournament's episodes into the registry as matches;
* ``league.payoff``: the payoff table, each pair's exponentially weighted win probability;
* ``league.matchmaking``: prioritised fictitious self-play (AlphaStar's f_hard, f_var) with a
  share of games against the latest self;
* ``league.ratings``: openskill ratings and the conservative rating mu - 3 sigma;
* ``league.config``: the league's settings (``configs/league/default.yaml``);
* ``league.plots``: ratings against training steps and the payoff heat map;
* ``league.table``: the league table's cells; ``league.report`` and ``league.serve``: the
  league page (``soccer-marl league report``, ``soccer-marl league serve``);
* ``league.train_config`` and ``league.trainer``: ``soccer-marl league train``, a PPO learner
  against the league (``configs/league/train-gated.yaml``, the default);
* ``league.ray_engine``: tournament episodes as Ray actors (``--ray``);
* ``league.cli``: ``soccer-marl tournament``, ``soccer-marl replay`` and ``soccer-marl
  watch``; ``league.league_cli``: ``soccer-marl league ...``.

The modules are imported on use, so that the command line starts quickly.
"""
