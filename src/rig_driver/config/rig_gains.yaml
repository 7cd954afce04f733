# Gains of eq. (15) for the rig tests: Table 2, V = -0.3 m/s (treadmill 0.3 m/s, reversing),
# P_psi2 = 10 as in the paper's experiment. P_Y and P_psi1 lie in the middle of the linear
# model's stable region (the region spans P_Y in about (-27, 0) rad/m and P_psi1 in about
# (0.2, 13) at this P_psi2; checked by test/test_rig_gains.cpp from linearise()/feedbackRow()).
P_Y: -10.0     # [rad/m]
P_psi1: 8.0    # [-]
P_psi2: 10.0   # [-]
V: -0.3        # [m/s]
