# Reversing along a straight line from an initial hitch-angle perturbation (paper 000, Table 1,
# V = -1 m/s, the paper's most stable point for P_psi2 = 10). Top-level keys are node names:
# each block is loaded into that node's private namespace by the launch files, then the launch
# arguments (speed:=, P_Y:=, ...) override single values.
trailer_plant:
  V: -1.0              # signed speed [m/s], reversing
  initial:
    psi2: 0.05         # initial hitch angle [rad] (2.9 deg)
  duration: 40.0       # sim time of the run [s]
  jackknife_limit: 1.2 # [rad]
trailer_controller:
  P_Y: -0.6566         # [rad/m]
  P_psi1: 6.182        # [-]
  P_psi2: 10.0         # [-]
  tau: 0.0             # feedback delay [s]
  T_f: 0.0             # measurement filter time constant [s]
  T_s: 0.0             # sample-and-hold period [s]
  reference:
    type: straight
