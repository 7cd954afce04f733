# Gains of eq. (15) for the full-scale combination (paper 000, Table 1) reversing at V = -1 m/s:
# the paper's most stable point for P_psi2 = 10 (section 3). The linear model's stable region at
# this P_psi2 spans about P_Y in (-2.1, 0) rad/m and P_psi1 in (3, 13); the rightmost root here
# is -0.3255 +- 0.2053i 1/s (eigenvalues of A + b k^T). Loaded into the controller's private ns.
P_Y: -0.6566   # [rad/m]
P_psi1: 6.182  # [-]
P_psi2: 10.0   # [-]
