# The neural network of DDE-BIFTOOL's demo1 (Engelborghs, Luzyanina, Samaey, DDE-BIFTOOL manual;
# after Shayer and Campbell, SIAM J. Appl. Math. 61 (2000) 673-700): two neurons with
# self-connection delay tau_s and mutual delays tau1, tau2,
#   x1' = -kappa x1 + beta tanh(x1(t - tau_s)) + a12 tanh(x2(t - tau2))
#   x2' = -kappa x2 + beta tanh(x2(t - tau_s)) + a21 tanh(x1(t - tau1))
# with the demo's values. The trivial equilibrium is 0; linearised there (d tanh = 1):
# A0 = -kappa I, A(tau_s) = beta I, A(tau1) = [[0, 0], [a21, 0]], A(tau2) = [[0, a12], [0, 0]].
description: DDE-BIFTOOL demo1, the neural network of Shayer and Campbell
states: [x1, x2]
parameters: {kappa: 0.5, beta: -1.0, a12: 1.0, a21: 2.34}
delays: {tau1: 0.2, tau2: 0.2, tau_s: 1.5}   # [s]
rhs:
  x1: "-kappa*x1 + beta*tanh(x1(t-tau_s)) + a12*tanh(x2(t-tau2))"
  x2: "-kappa*x2 + beta*tanh(x2(t-tau_s)) + a21*tanh(x1(t-tau1))"
equilibrium: [0, 0]
