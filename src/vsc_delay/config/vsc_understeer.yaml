# Paper 003 (Lu, Stepan, Lu, Takacs), understeer vehicle: Table 1 geometry, Table 2 tyre data.
# C_f a - C_r b = -4867.3 N m < 0 (eq. 28); nonlinear: mu_f = 0.9, mu_r = 1 (section 5)
# The linear model (--linear, section 4) uses C_f, C_r; the non-linear model (section 5) uses the
# PAC2002 map 'tyre' per axle (axle load of eq. 4 on one Table 2 tyre) scaled by mu_f / mu_r
# (lambda_muy). SI units, angles in rad.
m: 1475.0        # vehicle mass [kg]
I_z: 2400.0      # yaw inertia [kg m^2]
a: 1.206         # CG to front axle [m]
b: 1.434         # CG to rear axle [m]
C_f: 121778.0     # linear cornering stiffness, front axle [N/rad]
C_r: 105810.0     # linear cornering stiffness, rear axle [N/rad]
mu_f: 0.9        # friction scaling lambda_muy, front axle [-]
mu_r: 1.0        # friction scaling lambda_muy, rear axle [-]
g: 9.81          # gravity [m/s^2]
tyre:            # PAC2002 pure lateral slip, ISO signs (p_Ky1 < 0), Table 2
  p_Cy1: 1.267511
  p_Dy1: 0.900306
  p_Dy2: 0.16748
  p_Dy3: -0.431849
  p_Ey1: -0.346205
  p_Ey2: -0.10367
  p_Ey3: 0.1150635
  p_Ey4: -6.953865
  p_Ky1: -25.738824
  p_Ky2: 3.27049
  p_Ky3: -0.005365
  F_z0: 4500.0   # nominal load [N]
  gamma: 0.04    # camber [rad]
