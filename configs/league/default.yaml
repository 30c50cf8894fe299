# League self-play (league.config.LeagueConfig): the permanent members, the payoff table,
# matchmaking and ratings. These are the code defaults (tests check it); docs/league.md has the
# formulas.

# Members always in the league and always in the learner's pool: policy specs as
# policies.make_policy takes them, each registered under its own name (soccer-marl league init).
permanent: [frozen, scripted]

payoff:                # league.payoff.PayoffConfig
  rate: 0.01           # weight of the newest result; older ones decay by (1 - rate) a game
  prior: 0.5           # win probability of a pair without results
  prior_games: 1.0     # how many games the prior counts as (0: the results alone)
  draws: exclude       # a match no one won: exclude (left out, as M does) or half (0.5 each)

matchmaking:           # league.matchmaking.MatchmakingConfig (AlphaStar's PFSP)
  weighting: hard      # hard: (1 - x)^p, var: x (1 - x), uniform: 1; x = the learner's win prob
  p: 2.0               # exponent of f_hard
  self_play: 0.35      # share of games against the latest self
  max_learned: 0       # learned members in the pool: the latest this many (0: all)
  permanent_share: 0.0 # share of games spread evenly over the permanent members

ratings:               # league.ratings.RatingConfig (openskill); stored in a registry when made
  model: plackett_luce # or bradley_terry
  mu: 25.0             # a new member's mean ...
  sigma: 8.333333333333334  # ... and standard deviation (25 / 3)
  beta: 4.166666666666667   # performance noise (25 / 6)
  tau: 0.08333333333333333  # dynamics added before every update (25 / 300)
  draws: exclude       # a match no one won: exclude (not rated) or tie
  z: 3.0               # members rank by the conservative rating mu - z sigma

member_actions:        # league.config.MemberActions: how the members the learner meets act
  learned: mean        # mean: the policy's mean action; sample: from its Gaussian (seeded)
  permanent: mean      # (policy files only; hand-coded members act as they are)
