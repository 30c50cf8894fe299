# A tiny population for tests and the docs (seconds): two learners of league/train-tiny.yaml on
# one registry, a main agent and a main exploiter, in the trainer's own process each.
registry: population-tiny/league.sqlite
learners:
  - {out: population-tiny/main, config: league/train-tiny.yaml, role: main}
  - {out: population-tiny/exploiter, config: league/train-tiny.yaml, role: main_exploiter,
     seed: 1}
