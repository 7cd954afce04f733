# The scalar delay equation x'(t) = a x(t) + b x(t - tau) (Hayes' equation). Its characteristic
# roots are lambda = a + W_k(b tau e^{-a tau}) / tau, the branches k of Lambert W (closed form;
# test/test_system_file.cpp checks the engine against them). Asymptotically stable for every tau
# when a < -|b|; when b < -|a|, only below a critical delay (Hayes 1950).
description: scalar delay equation x' = a x + b x(t - tau)
states: [x]
parameters: {a: -0.5, b: -1.0}
delays: {tau: 1.0}   # [s]
A0: [["a"]]
A:
  tau: [["b"]]
