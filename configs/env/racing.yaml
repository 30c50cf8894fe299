# The racing task (soccer_marl.tasks.racing.RacingConfig). These are exactly the code defaults
# (tests/test_env_config.py checks it); override keys here, in a copy, or as keyword arguments
# of soccer_marl.parallel_env(task="racing", ...).

action_repeat: 5          # walking cycles (20 ms) per policy step: 10 Hz, the paper's rate
max_steps: 400            # policy steps: 40 s, the released code's 2000 cycles
settle_cycles: 30         # zero-request cycles after the spawn, before the first observation
action_limits: [0.9, 0.4, 5.235987755982989]  # |ux| m/s, |uy| m/s, |utheta| rad/s (300 deg/s)
normalized_actions: false # true: actions in [-1, 1], scaled by action_limits
perception_noise: true    # the walking engine senses noisy joint angles, orientation and gyro
walk: walk/default.yaml   # walking engine parameters
velocity_filter: 0.5      # alpha of the low-pass filter on the differentiated velocities
strict_options: false     # true: unknown reset options raise; false: they only warn
action_base: null         # a policy spec: actions are corrections added to its requests
                          # (policies.residual; the residual learner's: scripted)
start_margin: 0.5         # m behind the start line that still counts as on the track

reward:
  variant: paper          # paper: equation 11; released: forward term min(v_x, forward_cap)
  forward_cap: 0.9        # m/s
  paper:
    forward: 1.0          # v_x (m/s, along the track)
    spin_sideways: -0.005 # v_theta^2 + v_y^2
    effort: -0.05         # ux^2 + uy^2 + utheta^2 of the clipped request
    lateral_offset: -0.05 # y^2
    finish: 50.0          # crossed x = 18 m
    left_track: -10.0     # |y| > 2 m or behind the start by more than start_margin
    fell: -10.0           # torso centre below 0.2 m
  released:
    forward: 1.0
    spin_sideways: -0.005
    effort: -0.05
    lateral_offset: -0.05
    finish: 50.0
    left_track: -10.0
    fell: -10.0

render:
  width: 640
  height: 480
  distance: 4.0           # m from the followed point
  elevation: -40.0        # degrees
  azimuth: 135.0          # degrees
