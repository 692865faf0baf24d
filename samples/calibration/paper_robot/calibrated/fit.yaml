# @package _global_
# Fitted by cpgquad-calibrate to target 'paper_robot' (9 measurements),
# 40 tpe trials, seed 0, 3.0 s simulated per measurement. Loss 0.363 (start model 337.6).
# Start values: sim.lateral_friction = 0.5, cpg.X = 0.04, robot.servo_lag = 0.01
# Use: cpgquad-gaits --config-dir <this run folder> calibrated=fit
sim:
  lateral_friction: 0.28115003627906027
cpg:
  X: 0.0036339250498463992
robot:
  servo_lag: 0.2964490012182231
