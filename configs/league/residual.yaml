# The league of the residual learners (configs/league/population.yaml): the default league
# (league/default.yaml: payoff, PFSP, ratings) with every hand-coded opponent of the suite and
# the shipped ppo-dribble as permanent members, so that the main agent keeps beating what the
# suite judges it by while it learns to beat its own snapshots and the exploiters'.
permanent: [frozen, scripted, blocker, random, pursuer, guard, ppo-dribble]
matchmaking:
  weighting: hard      # PFSP's f_hard: the members it does not beat yet, most
  p: 2.0
  self_play: 0.2       # a fifth of the games against the latest self
  permanent_share: 0.3 # 30 % evenly over the suite's opponents and ppo-dribble: in the
                       # recorded run PFSP alone drew them rarely once the learner beat them
  max_learned: 0
