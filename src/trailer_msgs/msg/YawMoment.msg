# Yaw-moment command of the vehicle stability controller (paper 003 eq. 7).
Header header        # stamp: time the command was computed
float64 M_z          # yaw moment about the vertical axis [N m]
time state_stamp     # stamp of the newest state used; lockstep key and total-delay measurement
