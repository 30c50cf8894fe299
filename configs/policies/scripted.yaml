# The scripted dribbler (policies.scripted.ScriptedDribbler): choose a push direction toward the
# attacked end line (round a close opponent, along a side line), walk to a point behind the ball
# on that line (around the ball and the opponent, never pushing the ball backwards), face the
# push direction, push through the ball; shield it from a close opponent, keep inside the area.
# The side it pushes round an opponent is chosen once and kept while the situation lasts (and
# until reset()).
# These are the code defaults (tests check it); lengths in m, angles in rad, speeds in m/s, rad/s.

# approach
behind: 0.3            # approach point this far behind the ball
detour: 0.45           # lateral clearance when going around the ball ...
ball_clearance: 0.25   # ... when it lies this close to the way to the approach point
face_beyond: 0.5       # farther from the target than this: face the way it walks
walk_speed: 0.5        # most forward speed on the way to the approach point
side_speed: 0.15       # most sideways speed
position_gain: 1.5     # m/s per m of position error
turn_gain: 2.0         # rad/s per rad of heading error
max_turn: 1.0          # rad/s
turn_in_place: 0.6     # rad of heading error beyond which it turns on the spot

# push
push_window: 0.7       # push while the ball is up to this far ahead ...
push_width: 0.15       # ... at most this far to the side of the push line ...
push_heading: 0.35     # ... and the heading is within this of the push direction
push_speed: 0.4        # forward speed while pushing
push_lateral_gain: 2.0 # m/s per m of ball offset while pushing
push_turn_gain: 1.5    # rad/s per rad of heading error while pushing

# push direction
aim_y: 1.5             # aim the ball at the end line no farther out than this
aim_clearance: 0.0     # an opponent ahead of the ball this near the aim line: aim past it at
                       # the end of the aimed stretch on its open side (0: off; the game's
                       # striker: policies.game_player)
dodge_radius: 1.0      # an opponent this close to the ball ...
dodge_cone: 0.7        # ... and this near the push line (rad) is pushed around ...
dodge_width: 0.3       # ... or within this of the push line (its body and the ball)
max_push_angle: 1.0    # most angle of the push direction from +x (but for an opponent
                       # behind the ball or a line in the way)

# decisions kept
centred: 0.1           # rad: an opponent this near the push line is gone round on the side
                       # toward the middle of the field (farther off: the side away from it) ...
keep_cone: 0.3         # rad: ... and kept while the opponent stands no farther than this off
                       # the push line on the side it goes (farther: round the other side)
forget_radius: 1.5     # a side chosen round the opponent is kept until it is this far from
                       # the ball (or, for one in front of the ball, behind it)
scene_jump: 0.5        # the ball this much farther than at the last step: a new scene, every
                       # decision dropped

# the opponent
shield_radius: 0.8     # an opponent this close makes it shield the ball ...
shield_offset: 0.05    # ... keeping the ball this far to its side away from the opponent
avoid_radius: 0.55     # torso to torso: take out motion toward an opponent this close ...
avoid_gap: 0.3         # ... all of it at this distance ...
avoid_speed: 0.15      # ... and step away from it this fast ...
avoid_ball: 0.15       # ... but come as close as the ball is to the opponent plus this
pass_clearance: 0.45   # pass an opponent standing on the way this far off

# the area
area_margin: 0.2       # keep the torso this far inside the area's lines
