# @package _global_
# Fitted by cpgquad-calibrate to target 'paper_robot' (9 measurements),
# 60 tpe trials, seed 0, 3.0 s simulated per measurement. Loss 0.3778 (start model 337.6).
# Start values: sim.lateral_friction = 0.5, cpg.X = 0.04, robot.servo_lag = 0.01, robot.servo_max_velocity = 10.47
# Use: cpgquad-gaits --config-dir <this run folder> calibrated=fit
sim:
  lateral_friction: 0.30654535153709217
cpg:
  X: 0.009038217102414776
robot:
  servo_lag: 0.24840778802278882
  servo_max_velocity: 1.9912827133045263
