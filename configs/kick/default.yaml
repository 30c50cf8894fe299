# The shipped kick (soccer_marl.walking.kick.KickParams): the hand-set start, not tuned yet
# (benchmarks/README.md, "The kick"). `soccer-marl walk tune-kick` writes tuned ones.
shift_time: 0.6
shift: 0.012
lift_time: 0.35
lift_height: 0.07
retract: 0.06
swing_time: 0.08
reach: 0.14
kick_height: 0.04
return_time: 0.3
land_time: 0.3
unshift_time: 0.6
max_direction: 0.5
