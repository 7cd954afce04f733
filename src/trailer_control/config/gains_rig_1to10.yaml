# Gains of eq. (15) for the 1:10 rig (paper 000, Table 2) reversing at V = -0.3 m/s with
# P_psi2 = 10 as in the experiment (Fig. 5): the middle of the linear model's stable region, which
# spans about P_Y in (-26, 0) rad/m and P_psi1 in (2, 15) at P_Y = -10 (grid of the rightmost
# eigenvalue of A + b k^T); the rightmost root here is -0.742 +- 0.813i 1/s. Loaded into the
# controller's private ns.
P_Y: -10.0     # [rad/m]
P_psi1: 8.0    # [-]
P_psi2: 10.0   # [-]
