# @package _global_
# Fitted by cpgquad-calibrate to target 'paper_robot' (9 measurements),
# 8 tpe trials, seed 0, 3.0 s simulated per measurement. Loss 1.372 (start model 333.5).
# Start values: sim.lateral_friction = 0.5, cpg.X = 0.04, robot.servo_lag = 0.01
# Use: cpgquad-gaits --config-dir <this run folder> calibrated=fit
sim:
  lateral_friction: 0.8225254007598803
cpg:
  X: 0.07400242964936385
robot:
  servo_lag: 0.27485360224589744
