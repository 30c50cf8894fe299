# A walk for a 6.67 ms physics step (timestep: 0.006666666666666667 in a physics config, 3 steps
# per 20 ms cycle), measured in issue 9 but not the default (docs/physics.md, "Throughput").
# Output of `soccer-marl walk tune --start walk/default.yaml --generations 50 --popsize 16
# --sigma 0.05 --seed 20` run with PhysicsConfig.timestep = 0.02 / 3; its `soccer-marl bench
# walk` figures at that step are in benchmarks/results/walk_timestep_6.67ms.json.
# CMA-ES tuned walk (50 generations of 16): generation-best candidate 2, mean score 5.761 over 4 fresh seeds
step_period: 0.1180689013059546
double_support_ratio: 0.10016865186014881
walk_height: 0.3374701649472323
com_height: 0.51027185916051
com_offset_x: 0.028899825365090184
foot_separation: 0.05282974096611162
step_height: 0.05958289631190483
swing_ramp: 0.020856344676013147
torso_pitch: -0.06991116696603006
zmp_x_start: -0.0034571735657737968
zmp_x_end: 0.09799028718268474
zmp_y: 0.014360761608405801
zmp_shift_max: 0.0
velocity_blend: 0.17796776353149435
max_forward: 0.8056421992392468
max_backward: 0.23005781471894757
max_sideways: 0.3814681785948666
max_turn: 1.6000380711353965
accel_forward: 1.0649378450323126
decel_forward: 0.3741953623335519
accel_sideways: 0.5003283699081827
accel_turn: 3.6114441113855116
ankle_pitch_gain: -0.4020773861548961
ankle_roll_gain: 0.6792038034468846
hip_roll_gain: -0.011893786398370576
gyro_pitch_gain: -0.016570271302185136
gyro_roll_gain: 0.11148651799099313
step_pitch_gain: 0.23060098178792016
step_pitch_rate_gain: 0.005784829303209803
step_roll_gain: -0.29999999990881027
step_roll_rate_gain: -0.0036058541177617642
tilt_slowdown: 0.1000254561505483
swing_hip_roll: 0.0014051461813060079
