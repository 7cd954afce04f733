# The main job: reversing at the paper's gains (Table 1, V = -1 m/s, P_Y = -0.6566,
# P_psi1 = 6.182, P_psi2 = 10) from an initial hitch-angle perturbation, which decays until
# t = 60 s, then a 3.5 m lane change to the left over 20 s; 110 s of sim time in all.
# Top-level keys are node names.
trailer_plant:
  V: -1.0
  initial:
    psi2: 0.05         # [rad]
  duration: 110.0      # [s]
  jackknife_limit: 1.2
trailer_controller:
  P_Y: -0.6566
  P_psi1: 6.182
  P_psi2: 10.0
  tau: 0.0
  T_f: 0.0
  T_s: 0.0
  reference:
    type: lane_change
    Y0: 0.0
    width: 3.5
    start: 60.0
    duration: 20.0
