# The driver's calibration before zeroing (rig_calibrate.test): right signs and scales, zero
# angle offsets.
y_offset: 250000
psi1_offset: 0
psi2_offset: 0
psi2_sign: -1
