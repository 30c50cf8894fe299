# The scripted dribbler (policies.scripted.ScriptedDribbler): walk to a point behind the ball on
# its attacking line, face +x (its own attacking direction), push through the ball.
# These are the code defaults (tests check it); lengths in m, angles in rad, speeds in m/s, rad/s.
behind: 0.3            # approach point this far behind the ball
detour: 0.45           # lateral clearance when going around the ball
face_beyond: 0.5       # farther from the target than this: face the way it walks
walk_speed: 0.5        # most forward speed on the way to the approach point
side_speed: 0.15       # most sideways speed
position_gain: 1.5     # m/s per m of position error
turn_gain: 2.0         # rad/s per rad of heading error
max_turn: 1.0          # rad/s
turn_in_place: 0.6     # rad of heading error beyond which it turns on the spot
push_window: 0.7       # push while the ball is up to this far ahead ...
push_width: 0.15       # ... at most this far to the side ...
push_heading: 0.35     # ... and the heading is within this of +x
push_speed: 0.4        # forward speed while pushing
push_lateral_gain: 2.0 # m/s per m of ball offset while pushing
push_turn_gain: 1.5    # rad/s per rad of heading error while pushing
