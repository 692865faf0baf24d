# @package _global_
# Fitted by cpgquad-calibrate to target 'paper_robot' (9 measurements),
# 40 tpe trials, seed 0, 3.0 s simulated per measurement. Loss 0.4115 (start model 323.6).
# Start values: sim.lateral_friction = 0.5, cpg.X = 0.04, robot.servo_lag = 0.01
# Fitted at the physics step 1/4800 s (sim.substeps = 20, set below): the fit holds there
# Use: cpgquad-gaits --config-dir <this run folder> calibrated=fit
sim:
  substeps: 20
  lateral_friction: 0.3640700668375439
cpg:
  X: 0.002287415568534179
robot:
  servo_lag: 0.2167988303978045
