# The shipped walk: output of `soccer-marl walk tune` (CMA-ES), a chain of runs
# (runs tune3..tune9, each started from the previous result; the last:
# `soccer-marl walk tune --start <tune8> --generations 60 --popsize 16 --sigma 0.06 --seed 9`)
# CMA-ES tuned walk (60 generations of 16): generation-best candidate 1, mean score 6.932 over 4 fresh seeds
step_period: 0.11715655760097786
double_support_ratio: 0.10766908145085308
walk_height: 0.32915564477352677
com_height: 0.6177508004433974
com_offset_x: 0.027984767890844982
foot_separation: 0.05461058105839137
step_height: 0.0598132615144353
swing_ramp: 0.04562756235616433
torso_pitch: -0.041133158463190295
zmp_x_start: -0.00407370941156187
zmp_x_end: 0.09285844996531377
zmp_y: 0.01670593511786259
zmp_shift_max: 0.0
velocity_blend: 0.1878141538083103
max_forward: 0.8181218840065416
max_backward: 0.26392056077776793
max_sideways: 0.39103036984920825
max_turn: 1.6009498836282683
accel_forward: 0.8966021753231608
decel_forward: 0.43060078742382646
accel_sideways: 0.34737167371031047
accel_turn: 2.110192683227898
ankle_pitch_gain: -0.08975915139860247
ankle_roll_gain: 0.5608787181362058
hip_roll_gain: 0.08008021245092767
gyro_pitch_gain: -0.002012414142350011
gyro_roll_gain: 0.10394783269382407
step_pitch_gain: 0.14717815954436136
step_pitch_rate_gain: 0.004229427183923183
step_roll_gain: -0.22636212693611166
step_roll_rate_gain: -0.0007366223892887186
tilt_slowdown: 0.118944779867439
swing_hip_roll: -0.032512221295013716
