# soccer-marl league population (league.population): a main agent and a main exploiter trained
# at once on one registry, each with its own environment processes (one each: the two share
# this machine's cores), each resuming where its folder holds a checkpoint. With --ray each is
# a Ray actor. docs/league.md.
registry: runs/league/population.sqlite
learners:
  - {out: runs/league/main, config: league/train-gated.yaml, role: main, seed: 0, workers: 1}
  - {out: runs/league/exploiter, config: league/train-exploiter.yaml, role: main_exploiter,
     seed: 1, workers: 1}
