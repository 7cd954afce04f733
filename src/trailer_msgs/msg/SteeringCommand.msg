# Steering command of the car-trailer controller (paper 000 eq. 15).
Header header        # stamp: time the command was computed; frame_id: base_link
float64 steering_angle  # front-wheel steering angle delta, positive to the left (REP 103) [rad]
time state_stamp     # stamp of the newest state used; lockstep key and total-delay measurement
