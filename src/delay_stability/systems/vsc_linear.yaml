# Paper 003's continuous-time closed loop (section 4): the completely linearised single-track
# vehicle, eq. (13), with the delayed yaw-moment feedback of eqs. (18-19),
#   x' = A x(t) + B x(t - tau),  x = [v, r],  B = [[0, 0], [k_v, -k_r]].
# vsc_delay's rankOne(linearMatrix(p, u), k_v, k_r, tau) builds the same loop (vsc_stability
# roots --linear); its test test_vsc_analysis checks that this file gives its roots.
# Parameters: the oversteer vehicle of paper 003 (vsc_delay/config/vsc_oversteer.yaml), SI units;
# speed u [m/s] (> 0), gains k_v, k_r, delay tau [s].
description: paper 003, linear vehicle stability control loop with delayed feedback (eqs. 13, 18-19)
states: [v, r]
parameters:
  m: 1475.0
  I_z: 2400.0
  a: 1.206
  b: 1.434
  C_f: 170490.0
  C_r: 63486.0
  u: 25.0
  k_v: 0.5
  k_r: 3.0
delays: {tau: 0.1}
A0:
  - ["-(C_f + C_r)/(m*u)", "-(u + (C_f*a - C_r*b)/(m*u))"]
  - ["-(C_f*a - C_r*b)/(I_z*u)", "-(C_f*a^2 + C_r*b^2)/(I_z*u)"]
A:
  tau: [[0, 0], ["k_v", "-k_r"]]
