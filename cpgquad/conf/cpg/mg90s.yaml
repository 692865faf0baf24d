# The paper's CPG slowed down to what an MG90S can follow: at f = 4 Hz and R = 0.4 rad the peak
# joint speed is 2 pi f R = 10.05 rad/s, within the servo's 10.47 rad/s (the paper's 10 Hz asks
# for 25 rad/s). Use it for gaits meant for the real robot: cpgquad-export accepts them.
defaults:
  - cpg_schema
  - _self_

f: 4.0      # Hz; N = 1/(f dt) = 60 mini-steps per RL step
R: 0.4
X: 0.04
a_r: 20.0
a_x: 20.0
mu: 20.0
dt: ${sim.dt}
