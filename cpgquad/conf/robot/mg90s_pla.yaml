# The nominal robot (every scale factor 1), SI units. The paper (§III-B) gives the parts but not
# the sizes; these are ours, chosen for a ~130 g robot like the paper's.
defaults:
  - robot_schema
  - _self_

body_length: 0.110   # m; holds an Arduino Nano-size board, 4 MG90S (23 mm each) and two 14500 cells
body_width: 0.070    # m; two servos side by side across the body
body_height: 0.035   # m; a 14500 cell is 14 mm thick, the servos 22.5 mm tall
body_density: 408.0  # kg/m^3; so that the body box with board, servos and batteries weighs ~110 g
leg_length: 0.050    # m; 3D-printed leg
leg_radius: 0.005    # m
leg_density: 1240.0  # kg/m^3; PLA, printed solid
edge_offset: 0.010   # m; servo axis 10 mm in from the body's edges (the servo's half width)
foot: flat           # what touches the floor: flat, the rim of the printed leg's flat end (as
                     # printed); round, a hemispherical cap of the leg's radius, for robots
                     # with rounded feet. Its means settle worse as the physics step shrinks
                     # (studies/timestep_convergence.md section 4b)
# The servo model (cpgquad/envs/servo.py). hobby: the MG90S as the exported firmware drives it
# (one pulse per frame, lag, deadband, torque falling with speed); ideal: the paper's simulator
# (a PyBullet position motor updated every physics step, same stall torque and speed cap).
servo: hobby
servo_max_torque: 0.176   # N m; stall torque, Tower Pro MG90S datasheet: 1.8 kg cm at 4.8 V
                          # (1.8 x 0.0980665 = 0.1765); the same torque caps the ideal motor
servo_max_velocity: 10.47 # rad/s; no-load speed, MG90S datasheet: 0.1 s / 60 deg at 4.8 V
                          # (pi/3 / 0.1). The paper's 10 Hz, 0.4 rad CPG asks for 25 rad/s at
                          # peak: the servo cannot follow and the sim enforces it.
servo_lag: 0.01           # s; time constant of the position loop (speed = error / lag below
                          # the cap): our estimate for a micro servo's motor and gear train,
                          # the datasheet gives none. Fit it to your robot: cpgquad-calibrate
servo_deadband: 0.0079    # rad; MG90S datasheet dead band width 5 us, at 636.6 us/rad
                          # (conf/hardware/mg90s.yaml us_per_rad): errors this small are ignored
servo_frame_period_us: 20000  # 50 Hz frame analogue servos expect; the firmware cpgquad-export
                              # writes sends one pulse per servo per frame, and the simulated
                              # servo takes a new setpoint only then (one field for both)
joint_lower: -1.5707963267948966  # rad; the MG90S turns 180 deg, centred on the leg hanging down
joint_upper: 1.5707963267948966
