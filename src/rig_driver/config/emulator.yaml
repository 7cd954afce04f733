# The emulated rig (rig_rt --hal sim, started by launch/emulator.launch): flat `key: value`,
# rig_rt's keys (rig_rt/doc/rig_rt.md). Sensor offsets are "as mounted": the driver has to know
# them (config/rig_calibration.yaml) or find them (~calibrate).
period: 0.001             # controller and model step [s] (1 kHz)
measurement_every: 4      # measurement packet every 4 steps (250 Hz)
steering_limit: 0.5       # mechanical steering stop [rad]
counts_per_metre: 100000  # linear encoder [counts/m] (10 um)
y_offset: 250000          # encoder reading at the treadmill centre line [counts]
y_sign: 1
angle_counts_per_rev: 16384   # 14-bit magnetic rotary sensors
psi1_offset: 3021         # [counts]
psi1_sign: 1
psi2_offset: 16300        # near the wrap on purpose [counts]
psi2_sign: -1             # mounted upside down
encoder_noise: 0.5        # [counts]
angle_noise: 1.0          # [counts]
filter_tau: 0.01          # the controller's exponential filter of the measured signals [s]
servo_center: 1500        # [us]
servo_us_per_rad: 800     # [us/rad]
servo_sign: 1
servo_tau: 0.03           # servo first-order lag [s]
servo_rate: 6.0           # servo rate limit [rad/s]
servo_deadband: 0.002     # [rad]
servo_min_pulse: 1000     # the rig clamps every pulse to [min, max] [us]
servo_max_pulse: 2000     # [us]
servo_max_rate: 8000      # and its rate of change [us/s]
command_timeout: 0.1      # the controller's own command watchdog [s]
