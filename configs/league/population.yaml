# soccer-marl league population (league.population): a main agent (league/train-residual.yaml)
# and a main exploiter (league/train-exploiter.yaml), residual learners on the scripted
# dribbler, trained at once on one registry, each with its own environment process (the two
# share this machine's cores), each resuming where its folder holds a checkpoint. With --ray
# each is a Ray actor. benchmarks/selfplay.py --population judges its main agent; docs/league.md.
registry: runs/league/population.sqlite
learners:
  - {out: runs/league/main, config: league/train-residual.yaml, role: main, seed: 0}
  - {out: runs/league/exploiter, config: league/train-exploiter.yaml, role: main_exploiter,
     seed: 1}
