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
servo_max_torque: 0.20    # N m; MG90S 2.0-2.8 kg cm, the low end (boosted 5 V supply)
servo_max_velocity: 10.47 # rad/s; MG90S ~0.1 s per 60 deg. The paper's 10 Hz, 0.4 rad CPG asks
                          # for 25 rad/s at peak: the servo cannot follow and the sim enforces it.
joint_lower: -1.5707963267948966  # rad; the MG90S turns 180 deg, centred on the leg hanging down
joint_upper: 1.5707963267948966
