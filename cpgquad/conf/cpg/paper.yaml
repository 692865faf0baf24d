# CPG constants of the paper (§IV-A): f = 10 Hz, R = 0.4 rad, X = 0.04 rad, a_r = a_x = 20,
# mu_ij = 20 for i != j (mu_ii = 0). dt is the simulation step (the CPG updates once per
# physics step, so N = 1/(f dt) = 24 mini-steps per RL step, eq 23).
defaults:
  - cpg_schema
  - _self_

f: 10.0
R: 0.4
X: 0.04
a_r: 20.0
a_x: 20.0
mu: 20.0
dt: ${sim.dt}
