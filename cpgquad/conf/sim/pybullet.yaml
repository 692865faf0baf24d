# PyBullet simulation, servo model, reward (§V-A) and termination.
defaults:
  - sim_schema
  - _self_

dt: 0.004166666666666667  # s; 1/240, the CPG mini-step: one CPG update per mini-step (eq 23),
                          # N = 1/(f dt) = 24 per RL step at the paper's 10 Hz, as in the paper
substeps: 20              # physics steps per mini-step: PyBullet steps dt/20 = 1/4800 s (a 20 ms
                          # servo frame is 96 of them), the coarsest step at which the mean
                          # distances settle: 8 of 9 (body, gait) means within 5 % of 1/9600 s on
                          # 80 rollout seeds, the ninth within 2.1 % of 1/19200 s on 160. At
                          # 1/1200 s only 4 of 9 are within 5 % of 1/2400 s, and 1/240 s is off
                          # by 11-84 % (studies/timestep_convergence.md). sim=pybullet_fast is
                          # 1/1200 s at a third of the cost, for searches and training runs
solver_iterations: 50     # PyBullet's default; 100 moves no mean distance by 5 % at 1/2400 or
                          # 1/4800 s (40 seeds, same study), so the solver is converged in it
gravity: -9.81
# Contacts. Bullet combines two bodies' friction (and restitution) by multiplying them, so the
# floor gets 1.0 and the robot the values below: these ARE the effective foot-floor numbers.
lateral_friction: 0.5     # Coulomb mu of the PLA feet on the floor. PLA on common floors
                          # (wood, tile, laminate) is 0.2-0.7; a fit to the paper's robot gave
                          # ~0.35, and at >= 0.6 the 4 Hz mg90s gaits vault and fall
spinning_friction: 0.0    # m; no torsional friction: a 5 mm leg end has almost no contact patch
rolling_friction: 0.0     # m; the legs do not roll (their ends are flat discs)
restitution: 0.0          # PLA feet hitting the floor at < 0.3 m/s do not bounce measurably
contact_erp: 0.2          # Bullet's default: 20 % of a penetration removed per physics step,
                          # gentle enough not to pop the 130 g robot off the floor
global_cfm: 0.0           # rigid contacts and joints (no softness), Bullet's default
linear_damping: 0.0       # PyBullet damps every body by 0.04 by default, a made-up air drag:
angular_damping: 0.0      # at 4 cm/s air drag on this robot is negligible, so none
# The foot's shape is robot.foot (conf/robot). Not a key, fixed: every shape has PyBullet's
# collision margin of 1 mm (its URDF loader's; PyBullet cannot change it on a link). The loader
# turns a URDF cylinder into a convex mesh of its polygon, which carries the margin outside
# (a flat-footed robot stands 1 mm taller); a sphere keeps it inside its radius.
position_gain: 0.3        # robot.servo=ideal only: PyBullet position-motor gain, target speed
                          # 0.3/dt = 72 rad/s per rad of error (a 14 ms time constant; our choice)
velocity_gain: 1.0        # robot.servo=ideal only: PyBullet's default
alpha1: 0.001             # m; forward term (x_{n+1} - x_n)/alpha1 in mm per mini-step (our choice:
                          # the paper says the weights are "manually formulated" but not their values)
alpha2: 0.05              # weight of |theta|^2; ~5 % of the forward term of a good gait (our choice)
alive_bonus: 0.05         # r_alive per mini-step while standing (our choice)
max_tilt: 1.0             # rad; |roll| or |pitch| beyond ~57 deg counts as a fall (our choice)
min_height: 0.02          # m; the body centre lower than this is lying on its belly (h/2 = 17.5 mm)
settle_steps: 24          # mini-steps (0.1 s, 5 servo frames) at reset with joints at 0, so
                          # episodes start at rest and on a frame boundary
spawn_clearance: 0.002    # m; feet start 2 mm above the floor
