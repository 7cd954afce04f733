# As straight_perturbed, with the loop the rig has: a feedback delay and an exponential
# measurement filter (paper 000, section 4: "the exponential filtering of the measured signals
# may introduce relevant time delay"). Table 1, V = -1 m/s, the paper's gains.
trailer_plant:
  V: -1.0
  initial:
    psi2: 0.05
  duration: 40.0
  jackknife_limit: 1.2
trailer_controller:
  P_Y: -0.6566
  P_psi1: 6.182
  P_psi2: 10.0
  tau: 0.1             # [s]
  T_f: 0.05            # [s]
  T_s: 0.0
  tau_max: 1.0
  reference:
    type: straight
