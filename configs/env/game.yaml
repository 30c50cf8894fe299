# The soccer game (soccer_marl.tasks.game.GameConfig): the dribble's players on a pitch with
# goals. These are the code defaults (tests/test_env_config.py checks it); every dribble key
# (configs/env/dribble.yaml) applies too. Override keys here, in a copy, or as keyword
# arguments of soccer_marl.parallel_env(task="game", ...).

max_steps: 600            # policy steps: 60 s at 10 Hz
team_size: 1              # players per team: 1, or 2 (3) for a match of teams
pitch: 1v1                # soccer_marl.world.pitch.PITCHES: 1v1 (9 x 6 m) or robocup (30 x 20 m)
border: 1.0               # m beyond the field's lines a player may walk before it is out
ball_out: kick_in         # kick_in: the ball put back at rest where it left; end: the episode ends
kick_in_inset: 0.3        # m inside the line where a kicked-in ball is put
kick: kick/default.yaml   # the kick's parameters (soccer_marl.walking.kick.KickParams)
reward:
  variant: robust
  aim_width: 0.6          # m; ball_aim aims at the attacked goal's middle within this of y = 0
