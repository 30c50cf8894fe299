"""League self-play: the tournament runner and its episode database (ratings, matchmaking, the
registry and trainer come with their issues).

* ``league.episodes``: one head-to-head dribble episode (``EpisodeSpec``, ``EpisodeResult``,
  ``EpisodeRunner``);
* ``league.tournament``: matches and round robins, balanced and in parallel (``run``,
  ``TournamentConfig``);
* ``league.stats``: the paper's metric M, Wilson's interval, Table 5 and the crosstable;
* ``league.db``: the SQLite episode database (``EpisodeDB``);
* ``league.replay``: replay (and record) a stored episode;
* ``league.cli``: ``soccer-marl tournament`` and ``soccer-marl replay``.

The modules are imported on use, so that the command line starts quickly.
"""
