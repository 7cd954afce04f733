# Reversing lane change (the step paper 000 names as future work): straight and unperturbed
# until reference/start, then a smooth change of 3.5 m to the left over reference/duration.
# Table 1 vehicle, V = -1 m/s, the paper's gains. Top-level keys are node names.
trailer_plant:
  V: -1.0
  duration: 60.0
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
    Y0: 0.0            # starting lane [m]
    width: 3.5         # target lane offset, + to the left [m]
    start: 5.0         # [s] after the first state
    duration: 20.0     # [s] (20 m of reversing at 1 m/s)
