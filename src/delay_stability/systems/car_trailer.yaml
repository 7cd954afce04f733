# Paper 000's continuous-time closed loop: the linearised single-track car-trailer (eq. 18,
# Appendix: M x' = D x + b_raw delta) reversing straight at speed V, with the delayed state
# feedback of eq. (15), delta(t) = k^T x(t - tau), k = -[0, 0, 0, P_Y, P_psi1, P_psi2].
# trailer_control's TrailerStability::closedLoop builds the same loop (A = M^-1 D, b = M^-1 b_raw);
# its test test_trailer_stability checks that this file gives its roots. The filter, actuator lag
# and sampling of the vehicle tool are not in this file (sampling is a discrete map).
# State x = [sigma1, sigma2, sigma3, Y, psi1, psi2]; L = l_2 + l_c; sgn V = V / |V|.
# Parameters: paper 000 Table 1 (trailer_dynamics/config/car_trailer_full.yaml), SI units;
# V < 0 is reversing [m/s]; gains P_Y [rad/m], P_psi1, P_psi2 [-]; tau [s].
description: paper 000, reversing car-trailer with delayed state feedback (eqs. 15-19)
states: [sigma1, sigma2, sigma3, Y, psi1, psi2]
parameters:
  m1: 1300.0
  m2: 400.0
  J1: 1500.0
  J2: 160.0
  e_f: 1.4
  e_r: 1.6
  b: 1.8
  l_c: 0.7
  l_2: 1.3
  C_F: 20000.0
  C_R: 20000.0
  C_T: 20000.0
  V: -1.0
  P_Y: -0.6566
  P_psi1: 6.182
  P_psi2: 10.0
delays: {tau: 0.1}
M:
  - ["m1 + m2", "-m2*b", "-m2*l_c", 0, 0, 0]
  - ["-m2*b", "J1 + m2*b^2", "m2*b*l_c", 0, 0, 0]
  - ["-m2*l_c", "m2*b*l_c", "J2 + m2*l_c^2", 0, 0, 0]
  - [0, 0, 0, 1, 0, 0]
  - [0, 0, 0, 0, 1, 0]
  - [0, 0, 0, 0, 0, 1]
A0:   # D; s / V = 1 / |V|
  - ["(-C_F - C_R - C_T)/abs(V)", "(-C_F*e_f + C_R*e_r + C_T*b)/abs(V) - (m1 + m2)*V",
     "C_T*(l_2 + l_c)/abs(V)", 0, 0, "C_T*V/abs(V)"]
  - ["(-C_F*e_f + C_R*e_r + C_T*b)/abs(V)",
     "(-C_F*e_f^2 - C_R*e_r^2 - C_T*b^2)/abs(V) + V*m2*b",
     "-C_T*(l_2 + l_c)*b/abs(V)", 0, 0, "-C_T*b*V/abs(V)"]
  - ["C_T*(l_2 + l_c)/abs(V)", "-C_T*(l_2 + l_c)*b/abs(V) + V*m2*l_c",
     "-C_T*(l_2 + l_c)^2/abs(V)", 0, 0, "-C_T*(l_2 + l_c)*V/abs(V)"]
  - [1, 0, 0, 0, "V", 0]
  - [0, 1, 0, 0, 0, 0]
  - [0, -1, 1, 0, 0, 0]
A:    # b_raw k^T, rank one: B = b_raw = [C_F, C_F e_f, 0, 0, 0, 0] sgn V, C = k^T
  tau:
    B: [["C_F*V/abs(V)"], ["C_F*e_f*V/abs(V)"], [0], [0], [0], [0]]
    C: [[0, 0, 0, "-P_Y", "-P_psi1", "-P_psi2"]]
