# The rig driver's calibration (rig_driver/rig_driver), matching the emulated rig of
# config/emulator.yaml. For the real rig, measure counts_per_metre and the servo, and zero the
# angle sensors with  rosrun rig_driver rig_calibrate --out FILE  (vehicle straight).
counts_per_metre: 100000  # [counts/m]
y_offset: 250000          # encoder reading at Y = 0 [counts]
y_sign: 1
angle_counts_per_rev: 16384
psi1_offset: 3021         # [counts]
psi1_sign: 1
psi2_offset: 16300        # [counts]
psi2_sign: -1
belt_speed_sign: -1       # belt toward the car's front = reversing
servo_center: 1500        # [us]
servo_us_per_rad: 800     # [us/rad]
servo_sign: 1
servo_min_pulse: 1000     # [us]
servo_max_pulse: 2000     # [us]
max_steering: 0.4         # [rad]
max_rate: 4.0             # [rad/s]
command_timeout: 0.1      # [s]
link_timeout: 0.2         # [s]
estimator_tau: 0.02       # filter of the estimated speeds [s]
jackknife_limit: 1.2      # [rad]
keepalive_period: 0.01    # [s]
