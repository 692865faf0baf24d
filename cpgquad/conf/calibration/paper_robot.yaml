# Measured gait speeds of the paper's physical robot (§VI), the default target of cpgquad-calibrate.
#
# Source: Table IV, "time required to reach the end using different gaits under three ratios of
# leg lengths", with the course of Fig. 9: markers 1..5, 10 cm apart, so the robot covers 40 cm
# from the first marker to the last ("the end"). speed = 40 cm / time. (The issue's 3.6 cm/s for
# the fastest trot is the same reading: 40 cm / 11 s.) If the course was 50 cm, every speed is
# 1.25 x higher; a common scale like that mainly moves the fitted servo lag.
#
# Bodies: the paper does not print xi*. Its Fig. 6 cluster and Table II put the optimum at
# shorter front than hind legs; we take xi3* = 0.9, xi5* = 1.1 (a Table II grid point among the
# fastest there) and the other factors at 1. The three sets of §VI-A follow from it: xi3 < xi5
# is xi*; xi3 > xi5 swaps xi3* and xi5*; xi3 = xi5 replaces xi5* by xi3*.
#
# CPG: the paper's robot plays the joint targets recorded in simulation at the paper's CPG
# (§IV-A: f = 10 Hz, R = 0.4 rad, X = 0.04 rad), so every measurement is at f = 10 Hz.
# Pitch: the paper reports none.
#
# Left out: Fig. 10 (the gaits on xi* over one unstated recording time: trot and walk end between
# markers 3 and 4, pace at marker 1, the learned gait at marker 5). Its walk/trot/pace are the
# first row of Table IV again without a time, and the learned gait's phases are not printed
# (only "FL and HR nearly in phase, the other two a quarter cycle off"), so it cannot be
# simulated. It agrees with Table IV's ordering trot >= walk >> pace.
#
# Format (your own file: cpgquad-calibrate target=/path/to/file.yaml): a list of measurements,
# each with gait (walk | trot | pace) or phases (4 floats, rad, FL FR HL HR), morphology (the
# scale factors that differ from 1), f (CPG frequency, Hz), speed (cm/s, forward positive),
# optionally pitch (mean body pitch, deg, nose down positive), weight (default 1) and note.
name: paper_robot
measurements:
  - {note: "Table IV xi3<xi5 walk, 13 s", gait: walk, f: 10.0, speed: 3.077,
     morphology: {front_leg_length: 0.9, hind_leg_length: 1.1}}
  - {note: "Table IV xi3<xi5 trot, 11 s", gait: trot, f: 10.0, speed: 3.636,
     morphology: {front_leg_length: 0.9, hind_leg_length: 1.1}}
  - {note: "Table IV xi3<xi5 pace, 80 s", gait: pace, f: 10.0, speed: 0.500,
     morphology: {front_leg_length: 0.9, hind_leg_length: 1.1}}
  - {note: "Table IV xi3>xi5 walk, 18 s", gait: walk, f: 10.0, speed: 2.222,
     morphology: {front_leg_length: 1.1, hind_leg_length: 0.9}}
  - {note: "Table IV xi3>xi5 trot, 15 s", gait: trot, f: 10.0, speed: 2.667,
     morphology: {front_leg_length: 1.1, hind_leg_length: 0.9}}
  - {note: "Table IV xi3>xi5 pace, 150 s", gait: pace, f: 10.0, speed: 0.267,
     morphology: {front_leg_length: 1.1, hind_leg_length: 0.9}}
  - {note: "Table IV xi3=xi5 walk, 24 s", gait: walk, f: 10.0, speed: 1.667,
     morphology: {front_leg_length: 0.9, hind_leg_length: 0.9}}
  - {note: "Table IV xi3=xi5 trot, 20 s", gait: trot, f: 10.0, speed: 2.000,
     morphology: {front_leg_length: 0.9, hind_leg_length: 0.9}}
  - {note: "Table IV xi3=xi5 pace, 200 s", gait: pace, f: 10.0, speed: 0.200,
     morphology: {front_leg_length: 0.9, hind_leg_length: 0.9}}
