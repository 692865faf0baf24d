# Scale factors xi1..xi6 (paper order) applied to conf/robot, and their allowed range.
defaults:
  - morphology_schema
  - _self_

body_width: 1.0        # xi1
body_length: 1.0       # xi2
front_leg_length: 1.0  # xi3
front_leg_radius: 1.0  # xi4
hind_leg_length: 1.0   # xi5
hind_leg_radius: 1.0   # xi6
bounds:                # [low, high] per factor; the search space of the optimisers
  body_width: [0.8, 1.2]
  body_length: [0.8, 1.2]
  front_leg_length: [0.8, 1.2]
  front_leg_radius: [0.8, 1.2]
  hind_leg_length: [0.8, 1.2]
  hind_leg_radius: [0.8, 1.2]
