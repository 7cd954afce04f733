# A vehicle file with one bad value (l_c must be positive): the plant must refuse it.
m1: 1300.0
m2: 400.0
J1: 1500.0
J2: 160.0
e_f: 1.4
e_r: 1.6
b: 1.8
l_c: -0.7
l_2: 1.3
C_F: 20000.0
C_R: 20000.0
C_T: 20000.0
