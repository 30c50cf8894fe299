# The dribble task (soccer_marl.tasks.dribble.DribbleConfig). These are exactly the code defaults
# (tests/test_env_config.py checks it); override keys here, in a copy, or as keyword arguments
# of soccer_marl.parallel_env(task="dribble", ...).

action_repeat: 5          # walking cycles (20 ms) per policy step: 10 Hz, the paper's rate
max_steps: 3000           # policy steps: 300 s, the released code's 5000 steps of 3 cycles
team_size: 1              # players per team: 1, the paper's 1v1; 2 or 3, a match of two teams
settle_cycles: 30         # zero-request cycles after the spawn, before the first observation
action_limits: [0.9, 0.4, 5.235987755982989]  # |ux| m/s, |uy| m/s, |utheta| rad/s (300 deg/s)
normalized_actions: false # true: actions in [-1, 1], scaled by action_limits
perception_noise: true    # the walking engines sense noisy joint angles, orientation and gyro
walk: walk/default.yaml   # walking engine parameters
velocity_filter: 0.5      # alpha of the low-pass filter on the differentiated velocities
strict_options: false     # true: unknown reset options raise; false: they only warn
action_base: null         # a policy spec: actions are corrections added to its requests
                          # (policies.residual; the residual learner's: scripted)
spawn_scale: 1.0          # learner's spawn scale c without a curriculum
opponent_spawn_scale: 1.0 # opponent's spawn scale without a curriculum
respawn_opponent: true    # an internal opponent that falls or leaves the area is respawned
opponent_area_scale: 1.2  # ... when it leaves this many times the area
advance_curriculum: false # true: count this environment's own steps on its curriculum

reward:
  variant: robust         # robust: this project's default (docs/departures.md): tuned, and
                          # leaving the area, the ball out, falls and time cost the learner;
                          # paper: equation 12; released: the released code's equation;
                          # tuned: equation 12 without the proximity bonus
  gate_distance: 0.75     # m; released: the opponent term counts only while d_sb < this
  behind_distance: 0.2    # m; the point behind the ball (away from the attacked end line)
  aim_width: 1.5          # m; ball_aim aims at the attacked end line within this of y = 0
  paper:
    approach: 1.0         # d_sb(t-1) - d_sb(t), m
    proximity: 0.05       # exp(-d_sb)
    opponent_approach: -1.0  # d_ob(t-1) - d_ob(t), m
    ball_progress: 5.0    # ball displacement toward the end line the agent attacks, m
    dribbled: 10.0        # the ball crossed the end line the agent attacks
    opponent_dribbled: -10.0  # the ball crossed the end line the agent defends
    fell: -1.0            # the agent fell
    backward: 0.0         # min(ux, 0)
    behind: 0.0           # k(t-1) - k(t), k: distance to the point behind the ball, m
    facing: 0.0           # cos(yaw(t)) - cos(yaw(t-1)), yaw from the attacking direction
    out: 0.0              # the agent left the area
    ball_out: 0.0         # the ball crossed a side line
    time: 0.0             # 1 every step
    ball_aim: 0.0         # a(t-1) - a(t), a: ball to the attacked end line within aim_width of y = 0
    contact: 0.0          # the agent's body against the other robot's
    turning: 0.0          # utheta^2 of the request, (rad/s)^2
    knockdown: 0.0        # the other robot fell after contact (ends a match)
  released:
    approach: 1.0
    proximity: 0.05
    opponent_approach: -1.0
    ball_progress: 5.0
    dribbled: 10.0
    opponent_dribbled: 0.0
    fell: -1.0
    backward: 0.1
    behind: 0.0
    facing: 0.0
    out: 0.0
    ball_out: 0.0
    time: 0.0
    ball_aim: 0.0
    contact: 0.0
    turning: 0.0
    knockdown: 0.0
  tuned:
    approach: 1.0
    proximity: 0.0        # PPO farms it, standing beside the ball
    opponent_approach: -1.0
    ball_progress: 5.0
    dribbled: 10.0
    opponent_dribbled: -10.0
    fell: -1.0
    backward: 0.0
    behind: 0.0
    facing: 0.0
    out: 0.0
    ball_out: 0.0
    time: 0.0
    ball_aim: 0.0
    contact: 0.0
    turning: 0.0
    knockdown: 0.0
  robust:
    approach: 1.0
    proximity: 0.0
    opponent_approach: -1.0
    ball_progress: 0.0    # measured toward the middle of the line instead: ball_aim
    dribbled: 10.0
    opponent_dribbled: -10.0
    fell: -3.0            # three times equation 12's: falls end most contested episodes
    backward: 0.0
    behind: 1.0           # walk round a ball it has passed, to the point behind it
    facing: 0.0
    out: -10.0            # leaving the area no longer beats conceding
    ball_out: -3.0        # nor does pushing the ball over a side line
    time: -0.01           # standing beside the ball costs (about 1 over gamma's horizon)
    ball_aim: 5.0         # the ball toward the line's middle: toward a side line costs
    contact: -0.2         # a step against the other robot: the cause of nearly every fall
    turning: -0.02        # 0.18 a step at 3 rad/s: learners otherwise push the ball spinning
    knockdown: 0.0

spawn:
  ball_radius: 1.0        # m: ball within U[0, ball_radius] of the centre
  learner_x: [0.75, 1.6]  # |dx| from the ball, times c
  learner_y: [0.75, 1.25] # |dy| from the ball, times c
  opponent_x: [1.0, 2.0]  # |dx| from the ball, times the opponent's scale
  opponent_y: [0.75, 1.5] # |dy| from the ball, times the opponent's scale
  margin: 0.3             # m inside the area
  min_separation: 0.6     # m between the two torsos
  max_tries: 50

render:
  width: 640
  height: 480
  distance: 7.5           # m from the followed point (centroid of robots and ball)
  elevation: -40.0        # degrees
  azimuth: 90.0           # degrees
