# MuJoCo physics settings of soccer_marl (soccer_marl.physics_config.PhysicsConfig).
# Load with: soccer_marl.config.load(PhysicsConfig, "configs/physics.yaml").
# These are exactly the defaults in the code (tests/test_config.py checks it); copy this file and
# change keys to override them. The evidence behind the values is in docs/physics.md.

# Physics step (s). It must divide the 20 ms SimSpark cycle evenly: 0.005 gives 4 steps a cycle.
timestep: 0.005
# implicitfast integrates joint damping and the velocity servos' damping implicitly.
integrator: implicitfast
# Friction cone. "elliptic" with impratio 10 diverges in this model (docs/physics.md).
cone: pyramidal
# Ratio of frictional to normal constraint impedance (only matters much for elliptic cones).
impratio: 1.0
solver: Newton
jacobian: sparse
# Constraint solver iterations and line-search iterations per step.
iterations: 20
ls_iterations: 8
# Sliding friction of the ground and of every robot geom (the ball sets its own, BallConfig).
friction: 2.0
# Torsional friction of the soles (m: spin-resisting torque per newton of normal force); the feet
# use condim 4 so that a standing foot does not spin about the vertical.
foot_torsional_friction: 0.2
# Contact softness: [time constant (s), damping ratio]; the time constant must be >= 2 timesteps.
contact_solref: [0.02, 1.0]
# Rotor inertia (kg m^2) added to every hinge joint: keeps the light link bodies stable.
joint_armature: 0.01
# Viscous joint damping (N m s/rad).
joint_damping: 0.01
# Velocity-servo gain kv (N m per rad/s); the torque is clamped at SimSpark's 10 N m.
motor_gain: 10.0
# Gravity along z (m/s^2).
gravity: -9.81
