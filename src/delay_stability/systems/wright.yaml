# The linearised Wright equation x'(t) = -b x(t - tau) (b > 0): roots lambda = W_k(-b tau) / tau
# (Lambert W). Stable iff b tau < pi / 2; at b tau = pi / 2 a pair lambda = +-i b crosses (the
# delay margin tau = pi / (2 b)). The delay is written as an expression of a parameter: tau = h.
description: linearised Wright equation x' = -b x(t - tau)
states: [x]
parameters: {b: 1.0, h: 1.0}
delays: {tau: "h"}   # [s]
A0: [[0]]
A:
  tau: [["-b"]]
