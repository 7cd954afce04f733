# The rig (or its emulator): straight reversing on the treadmill, the controller alone (the rig
# is the plant). Gains and V come from rig_driver/config/rig_gains.yaml (Table 2, V = -0.3 m/s,
# P_psi2 = 10, middle of the stable region), loaded first by rig.launch; this file adds the
# loop settings; launch arguments override both.
trailer_controller:
  tau: 0.0
  T_f: 0.0
  T_s: 0.0
  state_timeout: 0.2   # [s] no fresh state -> zero steering
  reference:
    type: straight
