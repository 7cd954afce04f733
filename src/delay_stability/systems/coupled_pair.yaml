# Two identical units coupled through one delay (a linear ring of two neurons):
#   x1' = -c x1(t) + beta x2(t - tau),   x2' = -c x2(t) + beta x1(t - tau).
# A0 = -c I commutes with A1 = beta [[0, 1], [1, 0]] (eigenvalues +-beta), so the characteristic
# function factors, D = (lambda + c - beta e^{-lambda tau}) (lambda + c + beta e^{-lambda tau}),
# and the roots are lambda = -c + W_k(+-beta tau e^{c tau}) / tau (Lambert W, both signs).
# Stable for every tau when |beta| < c. When |beta| > c one factor has a real root > 0 (the
# in-phase one for beta > 0), and the other has the pair +-i sqrt(beta^2 - c^2) on the axis at
# tau = acos(-c / |beta|) / sqrt(beta^2 - c^2).
description: two units coupled through one delay, roots by Lambert W
states: [x1, x2]
parameters: {c: 1.0, beta: 0.8}
delays: {tau: 2.0}   # [s]
A0: [["-c", 0], [0, "-c"]]
A:
  tau: [[0, "beta"], ["beta", 0]]
